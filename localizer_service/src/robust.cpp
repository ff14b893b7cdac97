#include "uavloc/localization/robust.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "fit_common.hpp"
#include "uavloc/localization/error_model.hpp"

namespace uavloc::localization {
namespace {

using namespace detail;

using Ms = std::vector<const Measurement*>;

double loss(double u, const AlgorithmParams& p) { return robust_loss(u, p.robust_huber, p.robust_loss_scale); }
double weight(double u, const AlgorithmParams& p) { return robust_weight(u, p.robust_huber, p.robust_loss_scale); }

struct Fit {
  Eigen::Vector2d xy_m;
  double bias_m = 0;  // the GD module's constant range offset (0 unless params.range_bias_sigma_m > 0)
  double cost = 0;    // sum of rho(r_i / sigma_i) + the bias's prior
  bool converged = false;
};

// Per measurement: its sigma and its slant less the NLoS bias expected (range_error()).
struct Model {
  std::vector<double> sig, slant;
};

// The range model: slant_i = |W_i - q| + b + noise, b a constant per module with a Gaussian prior
// of range_bias_sigma_m (when > 0; else b = 0 and not an unknown).
double total_loss(const Ms& ms, const Model& md, const Eigen::Vector3d& q, double b, const AlgorithmParams& p) {
  double c = 0;
  for (size_t i = 0; i < ms.size(); ++i)
    c += loss(((ms[i]->waypoint_m - q).norm() + b - md.slant[i]) / md.sig[i], p);
  if (p.range_bias_sigma_m > 0) c += 0.5 * (b / p.range_bias_sigma_m) * (b / p.range_bias_sigma_m);
  return c;
}

// The normal equations of (x, y, b) at q, b with the robust weights there; the 3rd row and column
// are the bias's (its prior included); chi2 and wsum of the weighted whitened residuals.
struct Normal {
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  Eigen::Vector3d js = Eigen::Vector3d::Zero();  // sum w_i j_i s_i: how a range scale moves the fit
  double chi2 = 0, wsum = 0, rss = 0;
};
Normal normal(const Ms& ms, const Model& md, const Eigen::Vector3d& q, double b, const AlgorithmParams& p) {
  Normal n;
  for (size_t i = 0; i < ms.size(); ++i) {
    const Eigen::Vector3d diff = q - ms[i]->waypoint_m;
    const double rho = std::max(diff.norm(), 1e-9);
    const double r = rho + b - md.slant[i];
    Eigen::Vector3d j;
    j << diff.head<2>() / rho, 1.0;
    const double u = r / md.sig[i];
    const double wu = weight(u, p);
    const double w = wu / (md.sig[i] * md.sig[i]);
    n.H += w * j * j.transpose();
    n.g += w * r * j;
    n.js += w * md.slant[i] * j;
    n.chi2 += wu * u * u;
    n.wsum += wu;
    n.rss += r * r;
  }
  if (p.range_bias_sigma_m > 0) {
    const double pb = 1 / (p.range_bias_sigma_m * p.range_bias_sigma_m);
    n.H(2, 2) += pb;
    n.g(2) += pb * b;
  } else {
    n.H.row(2).setZero();
    n.H.col(2).setZero();
    n.H(2, 2) = 1;  // b stays 0
    n.g(2) = 0;
    n.js(2) = 0;
  }
  return n;
}

// Iteratively reweighted Gauss-Newton with step halving on the robust cost.
Fit irls(const Ms& ms, const Model& md, const Eigen::Vector2d& start, const AlgorithmParams& p) {
  Eigen::Vector3d q(start.x(), start.y(), p.gd_height_m);
  double b = 0;
  Fit out{start, 0, total_loss(ms, md, q, b, p), false};
  for (int it = 0; it < 2 * p.max_iterations; ++it) {
    const Normal n = normal(ms, md, q, b, p);
    const Eigen::Vector3d step = n.H.ldlt().solve(-n.g);
    if (!step.allFinite()) break;
    const double c0 = out.cost;
    double alpha = 1;
    bool decreased = false;
    Eigen::Vector3d next = q;
    double next_b = b, c1 = c0;
    for (int k = 0; k < 30; ++k, alpha /= 2) {
      next.head<2>() = q.head<2>() + alpha * step.head<2>();
      next_b = b + alpha * step(2);
      c1 = total_loss(ms, md, next, next_b, p);
      if (c1 <= c0) {
        decreased = true;
        break;
      }
    }
    if (!decreased) {
      out.converged = true;
      break;
    }
    q = next;
    b = next_b;
    out.cost = c1;
    // IRLS converges linearly: a micrometre step is converged for a position.
    if ((alpha * step).norm() < std::max(p.tolerance_m, 1e-6)) {
      out.converged = true;
      break;
    }
  }
  out.xy_m = q.head<2>();
  out.bias_m = b;
  if (!out.xy_m.allFinite() || !std::isfinite(b)) out.converged = false;
  return out;
}

}  // namespace

double rolling_sigma_m(const AlgorithmParams& p) { return p.gamma_d_m / std::sqrt(-2.0 * std::log(0.05)); }

bool robust_usable(const Measurement& m, const AlgorithmParams& p) {
  if (!m.waypoint_m.allFinite() || !std::isfinite(m.slant_m) || m.slant_m <= 0 ||
      !std::isfinite(m.ground_m))
    return false;
  return m.ground_m >= p.min_ground_distance_m &&
         m.ground_m >= p.robust_min_d_over_h * std::abs(m.waypoint_m.z() - p.gd_height_m);
}

RangeError range_error(const Measurement& m, const AlgorithmParams& p) {
  RangeError e;
  if (p.environment != Environment::kOpen && p.nlos_bias_m > 0) {
    const double dz = std::abs(m.waypoint_m.z() - p.gd_height_m);
    const double elevation_deg = std::atan2(dz, std::max(m.ground_m, 1e-9)) * 180.0 / M_PI;
    // NLoS ranges exist up to nlos_range_m: a longer one is LoS unless its bias made it longer.
    const double beyond = std::max(0.0, m.slant_m - p.nlos_range_m);
    e.nlos_probability = (1 - los_probability(elevation_deg, p.environment)) * std::exp(-beyond / p.nlos_bias_m);
    const double q = e.nlos_probability, mu = p.nlos_bias_m;
    e.bias_m = q * mu;                  // mixture of 0 and an exponential of mean mu
    e.variance_m2 = q * mu * mu * (2 - q);
  }
  return e;
}

double measurement_sigma_m(const Measurement& m, const AlgorithmParams& p) {
  const double s = std::max(m.slant_m, 1e-6);
  const double sig_s = p.eps_s_m / 2, sig_z = p.gamma_h_m / 1.959964;
  const double sig_xy = p.drift_corrected ? p.drift_sigma_xy_m : rolling_sigma_m(p);
  const double dz = m.waypoint_m.z() - p.gd_height_m;
  const double v = sig_s * sig_s + sig_xy * sig_xy * (m.ground_m / s) * (m.ground_m / s) +
                   sig_z * sig_z * (dz / s) * (dz / s) + range_error(m, p).variance_m2;
  return std::sqrt(std::max(v, 1e-12));
}

double cramer_rao_bound_m(std::span<const Measurement> measurements, const Eigen::Vector2d& xy_m,
                          const AlgorithmParams& p) {
  // The Fisher information of (x, y) and, when modelled, the module's range bias with its prior
  // (the bound of what robust estimates); the position's block of its inverse.
  Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
  const Eigen::Vector3d q(xy_m.x(), xy_m.y(), p.gd_height_m);
  for (const Measurement& m : measurements) {
    const Eigen::Vector3d diff = q - m.waypoint_m;
    const double rho = diff.norm();
    if (!(rho > 0)) continue;
    Eigen::Vector3d g;
    g << diff.head<2>() / rho, 1.0;
    const double s = measurement_sigma_m(m, p);
    F += g * g.transpose() / (s * s);
  }
  const Eigen::Matrix2d Fxy = F.topLeftCorner<2, 2>();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(Fxy);
  if (!(eig.eigenvalues()(0) > 1e-12 * std::max(1.0, eig.eigenvalues()(1))))
    return std::numeric_limits<double>::quiet_NaN();
  if (!(p.range_bias_sigma_m > 0)) return std::sqrt(Fxy.inverse().trace());
  F(2, 2) += 1 / (p.range_bias_sigma_m * p.range_bias_sigma_m);
  return std::sqrt(F.inverse().topLeftCorner<2, 2>().trace());
}

Result robust(std::span<const Measurement> measurements, const AlgorithmParams& p) {
  Ms ms;
  size_t too_near = 0;
  for (const Measurement& m : measurements) {
    if (!m.waypoint_m.allFinite() || !std::isfinite(m.slant_m) || m.slant_m <= 0 ||
        !std::isfinite(m.ground_m))
      continue;
    if (!robust_usable(m, p)) {
      ++too_near;
      continue;
    }
    ms.push_back(&m);
  }
  std::sort(ms.begin(), ms.end(),
            [](const Measurement* a, const Measurement* b) { return canonical_less(*a, *b); });
  const size_t n = ms.size();
  if (n < 3) {
    return NotLocalized{format("insufficient: %zu usable measurements, need 3 (%zu nearer than "
                               "d_min %.1f m excluded)",
                               n, too_near, p.min_ground_distance_m),
                        n};
  }
  Model md;
  md.sig.resize(n);
  md.slant.resize(n);
  for (size_t i = 0; i < n; ++i) {
    md.sig[i] = measurement_sigma_m(*ms[i], p);
    md.slant[i] = ms[i]->slant_m - range_error(*ms[i], p).bias_m;
  }

  // The linearised circle system (fit_common.hpp) gives the start and tells collinear geometry.
  const Linearised lin = linearise(ms);
  const Eigen::Vector2d& centre = lin.centre;
  const double spread_major_m = lin.spread_major_m, spread_minor_m = lin.spread_minor_m;
  if (!(spread_minor_m >= p.min_spread_m) ||
      !(spread_minor_m >= p.min_spread_ratio * spread_major_m)) {
    return NotLocalized{format("degenerate geometry: waypoints nearly collinear (cross-track "
                               "spread %.2f m, along %.1f m; e.g. one scan only)",
                               spread_minor_m, spread_major_m),
                        n};
  }
  const Eigen::Vector2d start = lin.start();
  Fit fit = irls(ms, md, start, p);
  if (!fit.converged)
    return NotLocalized{format("diverged: robust Gauss-Newton did not converge in %d iterations",
                               2 * p.max_iterations),
                        n};
  // The mirror across the waypoints' principal axis: keep the better minimum, refuse a tie.
  const Eigen::Vector2d axis = lin.svd.matrixV().col(0);
  const Eigen::Vector2d rel = fit.xy_m - centre;
  const Eigen::Vector2d mirror = centre + 2 * rel.dot(axis) * axis - rel;
  if ((mirror - fit.xy_m).norm() > 2 * kDistinctMinimum_m) {
    const Fit other = irls(ms, md, mirror, p);
    if (other.converged && (other.xy_m - fit.xy_m).norm() > kDistinctMinimum_m) {
      const Fit best = other.cost < fit.cost ? other : fit;
      const Fit alt = other.cost < fit.cost ? fit : other;
      // Costs are in whitened units: 2 * delta is a chi-square difference.
      const double delta_chi2 = 2 * (alt.cost - best.cost);
      if (delta_chi2 < kChi2_1dof_997) {
        return NotLocalized{format("degenerate geometry: (%.1f, %.1f) and its mirror (%.1f, %.1f) "
                                   "fit alike (delta chi2 %.1f)",
                                   best.xy_m.x(), best.xy_m.y(), alt.xy_m.x(), alt.xy_m.y(),
                                   delta_chi2),
                            n};
      }
      fit = best;
    }
  }
  double max_slant_m = 0;
  for (const Measurement* m : ms) max_slant_m = std::max(max_slant_m, m->slant_m);
  if ((fit.xy_m - centre).norm() > 2 * max_slant_m + spread_major_m)
    return NotLocalized{"diverged: solution farther from the waypoints than any range", n};

  // Covariance at the solution with the final robust weights; the position's marginal over the
  // range bias (the 3x3 inverse's 2x2 block): where the geometry cannot tell the bias, its prior's
  // uncertainty is in the region.
  const Eigen::Vector3d q(fit.xy_m.x(), fit.xy_m.y(), p.gd_height_m);
  const Normal nq = normal(ms, md, q, fit.bias_m, p);
  const double chi2 = nq.chi2, rss = nq.rss, wsum = nq.wsum;
  const Eigen::Matrix2d H = nq.H.topLeftCorner<2, 2>();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> h_eig(H);
  if (!(h_eig.eigenvalues()(0) > 1e-12 * std::max(1.0, h_eig.eigenvalues()(1))))
    return NotLocalized{"degenerate geometry: singular normal equations at the solution", n};
  const Eigen::Matrix3d H3_inv = nq.H.inverse();
  Eigen::Matrix2d H_inv = H3_inv.topLeftCorner<2, 2>();
  // A range scale error k (every slant (1 + k) times the true one) moves the fit by k H^-1 sum w j s:
  // carried along that direction with its sigma.
  if (p.range_scale_sigma > 0) {
    const Eigen::Vector2d vk = (H3_inv * nq.js).head<2>();
    H_inv += p.range_scale_sigma * p.range_scale_sigma * vk * vk.transpose();
  }
  const double dof = std::max(1.0, wsum - 2);
  const double scale = std::max(1.0, chi2 / dof);
  const double sigma_roll = rolling_sigma_m(p);
  Estimate e;
  e.xy_m = fit.xy_m;
  e.cov_m2 = scale * H_inv + (p.drift_corrected ? p.drift_cov_m2
                                                      : sigma_roll * sigma_roll * Eigen::Matrix2d::Identity());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> cov_eig(e.cov_m2);
  e.bound_m = std::sqrt(kChi2_2dof_95 * std::max(0.0, cov_eig.eigenvalues()(1)));
  e.measurements_used = n;
  if (p.range_bias_sigma_m > 0) e.range_bias_m = fit.bias_m;
  e.rms_residual_m = std::sqrt(rss / static_cast<double>(n));
  std::vector<Measurement> used;
  used.reserve(n);
  for (const Measurement* m : ms) used.push_back(*m);
  e.crb_m = p.drift_corrected ? p.drift_crb_m : cramer_rao_bound_m(used, fit.xy_m, p);
  return e;
}

}  // namespace uavloc::localization
