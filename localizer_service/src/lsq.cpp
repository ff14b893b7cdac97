#include "uavloc/localization/lsq.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

#include "fit_common.hpp"

namespace uavloc::localization {
namespace {

using namespace detail;

struct Residuals {
  Eigen::VectorXd r;
  Eigen::MatrixXd J;  // d r / d (x, y)
};

double cost(const std::vector<const Measurement*>& ms, const Eigen::Vector3d& p) {
  double c = 0;
  for (const Measurement* m : ms) {
    const double r = (m->waypoint_m - p).norm() - m->slant_m;
    c += r * r;
  }
  return c;
}

Residuals residuals(const std::vector<const Measurement*>& ms, const Eigen::Vector3d& p) {
  const auto n = static_cast<Eigen::Index>(ms.size());
  Residuals out{Eigen::VectorXd(n), Eigen::MatrixXd(n, 2)};
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d diff = p - ms[static_cast<size_t>(i)]->waypoint_m;
    const double rho = std::max(diff.norm(), 1e-9);
    out.r(i) = rho - ms[static_cast<size_t>(i)]->slant_m;
    out.J(i, 0) = diff.x() / rho;
    out.J(i, 1) = diff.y() / rho;
  }
  return out;
}

// sigma^2 of the slant residuals: RSS / (n - 2), floored at (eps_s / 2)^2 so that a perfect fit of
// few measurements does not claim zero error.
double fitted_sigma2(double rss, size_t n, const AlgorithmParams& params) {
  const double floor = params.eps_s_m / 2;
  return n > 2 ? std::max(rss / static_cast<double>(n - 2), floor * floor) : floor * floor;
}

// The covariance of the fit's score sum_i J_i r_i when the residuals are correlated in time (a GPS
// error that drifts or steps moves the waypoints of successive measurements alike): Newey and
// West's estimator (Bartlett kernel) over the scores in time order, with Andrews' (1991) AR(1)
// plug-in bandwidth. Independent residuals give about sum_i J_i J_i^T r_i^2, i.e. the classic
// sigma^2 J^T J; correlated ones more. (J^T J)^-1 Omega (J^T J)^-1 is then the sandwich covariance.
Eigen::Matrix2d score_covariance_hac(const std::vector<const Measurement*>& ms, const Residuals& res) {
  const auto n = static_cast<Eigen::Index>(ms.size());
  std::vector<Eigen::Index> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    return ms[static_cast<size_t>(a)]->stamp_ns < ms[static_cast<size_t>(b)]->stamp_ns;
  });
  Eigen::MatrixXd z(n, 2);
  for (Eigen::Index k = 0; k < n; ++k) z.row(k) = res.J.row(order[static_cast<size_t>(k)]) * res.r(order[static_cast<size_t>(k)]);
  // Andrews' AR(1) rule, per score component: alpha = sum 4 rho^2 s^4 / ((1-rho)^6 (1+rho)^2)
  // over sum s^4 / (1-rho)^4, bandwidth 1.1447 (alpha n)^(1/3).
  double num = 0, den = 0;
  for (int a = 0; a < 2; ++a) {
    double sxy = 0, sxx = 0;
    for (Eigen::Index k = 1; k < n; ++k) {
      sxy += z(k, a) * z(k - 1, a);
      sxx += z(k - 1, a) * z(k - 1, a);
    }
    if (!(sxx > 0)) continue;
    const double rho = std::clamp(sxy / sxx, -0.97, 0.97);
    double e2 = 0;
    for (Eigen::Index k = 1; k < n; ++k) e2 += std::pow(z(k, a) - rho * z(k - 1, a), 2);
    const double s2 = e2 / static_cast<double>(n - 1);
    num += 4 * rho * rho * s2 * s2 / (std::pow(1 - rho, 6) * std::pow(1 + rho, 2));
    den += s2 * s2 / std::pow(1 - rho, 4);
  }
  const double alpha = den > 0 ? num / den : 0;
  const auto lags = std::min<Eigen::Index>(
      n - 1, static_cast<Eigen::Index>(std::floor(1.1447 * std::cbrt(alpha * static_cast<double>(n)))));
  Eigen::Matrix2d omega = z.transpose() * z;
  for (Eigen::Index l = 1; l <= lags; ++l) {
    const Eigen::Matrix2d gamma = z.bottomRows(n - l).transpose() * z.topRows(n - l);
    omega += (1 - static_cast<double>(l) / static_cast<double>(lags + 1)) * (gamma + gamma.transpose());
  }
  return omega * static_cast<double>(n) / static_cast<double>(std::max<Eigen::Index>(n - 2, 1));
}

struct GaussNewton {
  Eigen::Vector2d xy_m;
  double cost = 0;  // sum of squared slant residuals at xy_m
  bool converged = false;
};

// Gauss-Newton on the slant residuals |W_i - (x, y, z_gd)| - s_i, halving the step until the cost
// does not increase.
GaussNewton gauss_newton(const std::vector<const Measurement*>& ms, const Eigen::Vector2d& start,
                         const AlgorithmParams& params) {
  Eigen::Vector3d p(start.x(), start.y(), params.gd_height_m);
  GaussNewton out{start, cost(ms, p), false};
  for (int it = 0; it < params.max_iterations; ++it) {
    const Residuals res = residuals(ms, p);
    const Eigen::Matrix2d JtJ = res.J.transpose() * res.J;
    const Eigen::Vector2d g = res.J.transpose() * res.r;
    const Eigen::Vector2d step = JtJ.ldlt().solve(-g);
    if (!step.allFinite()) break;
    const double c0 = res.r.squaredNorm();
    double alpha = 1, c1 = c0;
    Eigen::Vector3d next = p;
    bool decreased = false;
    for (int k = 0; k < 30; ++k, alpha /= 2) {
      next.head<2>() = p.head<2>() + alpha * step;
      c1 = cost(ms, next);
      if (c1 <= c0) {
        decreased = true;
        break;
      }
    }
    if (!decreased) {
      out.converged = true;  // no step improves the cost: p is the minimum to rounding
      break;
    }
    p = next;
    out.cost = c1;
    if ((alpha * step).norm() < params.tolerance_m) {
      out.converged = true;
      break;
    }
  }
  out.xy_m = p.head<2>();
  if (!out.xy_m.allFinite()) out.converged = false;
  return out;
}

}  // namespace

Result lsq(std::span<const Measurement> measurements, const AlgorithmParams& params) {
  std::vector<const Measurement*> ms;
  size_t too_near = 0;
  for (const Measurement& m : measurements) {
    if (!m.waypoint_m.allFinite() || !std::isfinite(m.slant_m) || m.slant_m <= 0 ||
        !std::isfinite(m.ground_m))
      continue;
    if (m.ground_m < params.min_ground_distance_m) {
      ++too_near;
      continue;
    }
    ms.push_back(&m);
  }
  const size_t n = ms.size();
  if (n < 3) {
    return NotLocalized{format("insufficient: %zu usable measurements, need 3 (%zu nearer than "
                               "d_min %.1f m excluded)",
                               n, too_near, params.min_ground_distance_m),
                        n};
  }

  // The linearised circle system (fit_common.hpp) gives the start and tells collinear geometry.
  const Linearised lin = linearise(ms);
  const Eigen::Vector2d& centre = lin.centre;
  const double spread_major_m = lin.spread_major_m, spread_minor_m = lin.spread_minor_m;
  if (!(spread_minor_m >= params.min_spread_m) ||
      !(spread_minor_m >= params.min_spread_ratio * spread_major_m)) {
    return NotLocalized{format("degenerate geometry: waypoints nearly collinear (cross-track "
                               "spread %.2f m, along %.1f m; e.g. one scan only)",
                               spread_minor_m, spread_major_m),
                        n};
  }
  const Eigen::Vector2d u = lin.svd.solve(lin.b);

  double max_slant_m = 0;
  for (const Measurement* m : ms) max_slant_m = std::max(max_slant_m, m->slant_m);
  GaussNewton gn = gauss_newton(ms, centre + u, params);
  if (!gn.xy_m.allFinite())
    return NotLocalized{"diverged: Gauss-Newton produced a non-finite position", n};
  if (!gn.converged) {
    return NotLocalized{format("diverged: Gauss-Newton did not converge in %d iterations",
                               params.max_iterations),
                        n};
  }

  // Mirror ambiguity: waypoints close to one line fit the solution's mirror image across that line
  // almost as well (the spread check above catches exact collinearity, this the near misses).
  // Refit from the mirror; when that lands on a distinct minimum, keep the better of the two, and
  // give up when their costs do not differ by a clear margin (chi-square, 1 dof, 99.7 %).
  const Eigen::Vector2d axis = lin.svd.matrixV().col(0);
  const Eigen::Vector2d rel = gn.xy_m - centre;
  const Eigen::Vector2d mirror = centre + 2 * rel.dot(axis) * axis - rel;
  if ((mirror - gn.xy_m).norm() > 2 * kDistinctMinimum_m) {
    const GaussNewton other = gauss_newton(ms, mirror, params);
    if (other.converged && (other.xy_m - gn.xy_m).norm() > kDistinctMinimum_m) {
      const GaussNewton& best = other.cost < gn.cost ? other : gn;
      const double delta_chi2 =
          std::abs(other.cost - gn.cost) / fitted_sigma2(best.cost, n, params);
      if (delta_chi2 < kChi2_1dof_997) {
        const GaussNewton& alt = other.cost < gn.cost ? gn : other;
        return NotLocalized{format("degenerate geometry: (%.1f, %.1f) and its mirror (%.1f, %.1f) "
                                   "fit alike (delta chi2 %.1f)",
                                   best.xy_m.x(), best.xy_m.y(), alt.xy_m.x(), alt.xy_m.y(),
                                   delta_chi2),
                            n};
      }
      gn = GaussNewton(best);  // copy: best may alias gn
    }
  }

  const Eigen::Vector3d p(gn.xy_m.x(), gn.xy_m.y(), params.gd_height_m);
  const double from_centre_m = (gn.xy_m - centre).norm();
  if (from_centre_m > 2 * max_slant_m + spread_major_m) {
    return NotLocalized{format("diverged: solution %.0f m from the waypoints, farther than any "
                               "range",
                               from_centre_m),
                        n};
  }
  const Residuals res = residuals(ms, p);
  const double rss = res.r.squaredNorm();
  const double sigma2 = fitted_sigma2(rss, n, params);
  const Eigen::Matrix2d JtJ = res.J.transpose() * res.J;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> jtj_eig(JtJ);
  if (!(jtj_eig.eigenvalues()(0) > 1e-12 * std::max(1.0, jtj_eig.eigenvalues()(1)))) {
    return NotLocalized{"degenerate geometry: singular normal equations at the solution", n};
  }
  Estimate e;
  e.xy_m = gn.xy_m;
  // Rolling error: per-axis sigma of a 2-D Gaussian within gamma_d 95 % of the time.
  const double sigma_roll = params.gamma_d_m / std::sqrt(-2.0 * std::log(0.05));
  const Eigen::Matrix2d JtJ_inv = JtJ.inverse();
  // The fit's own part: the classic sigma^2 (J^T J)^-1, or the sandwich where the residuals are
  // correlated in time and say more (the larger along every direction: the classic's floor stays).
  Eigen::Matrix2d fit_cov = sigma2 * JtJ_inv;
  {
    const Eigen::Matrix2d hac = JtJ_inv * score_covariance_hac(ms, res) * JtJ_inv;
    const Eigen::Matrix2d extra = psd_part(0.5 * (hac + hac.transpose()) - fit_cov);
    if (extra.allFinite()) fit_cov += extra;
  }
  // The GPS term: gamma_d's, or what the joint drift fit saw over this GD's measurements where it
  // is larger along some direction.
  Eigen::Matrix2d gps_cov = sigma_roll * sigma_roll * Eigen::Matrix2d::Identity();
  if (params.gps_error_m2.allFinite() && params.gps_error_m2 != Eigen::Matrix2d::Zero())
    gps_cov += psd_part(0.5 * (params.gps_error_m2 + params.gps_error_m2.transpose()) - gps_cov);
  e.cov_m2 = fit_cov + gps_cov;
  // Systematic range errors the fit cannot see in its residuals (a module's constant offset b, a
  // scale k common to every range): the estimate moves by (J^T J)^-1 J^T times the ranges' shift
  // (1 b, s k), so each prior's variance enters along that direction.
  if (params.range_bias_sigma_m > 0 || params.range_scale_sigma > 0) {
    Eigen::VectorXd slants(res.r.size());
    for (Eigen::Index i = 0; i < slants.size(); ++i) slants(i) = ms[static_cast<size_t>(i)]->slant_m;
    const Eigen::Vector2d vb = JtJ_inv * res.J.transpose() * Eigen::VectorXd::Ones(res.r.size());
    const Eigen::Vector2d vk = JtJ_inv * res.J.transpose() * slants;
    const double sb = params.range_bias_sigma_m, sk = params.range_scale_sigma;
    e.cov_m2 += sb * sb * vb * vb.transpose() + sk * sk * vk * vk.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> cov_eig(e.cov_m2);
  e.bound_m = std::sqrt(kChi2_2dof_95 * std::max(0.0, cov_eig.eigenvalues()(1)));
  e.measurements_used = n;
  e.rms_residual_m = std::sqrt(rss / static_cast<double>(n));
  return e;
}

}  // namespace uavloc::localization
