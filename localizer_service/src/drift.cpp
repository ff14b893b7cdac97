#include "uavloc/localization/drift.hpp"

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <limits>

#include "fit_common.hpp"
#include "uavloc/localization/robust.hpp"
#include "uavloc/runtime/clock.hpp"

namespace uavloc::localization {
namespace {

struct Obs {
  const Measurement* m;
  size_t gd;        // index into the unknowns' GD blocks
  size_t knot;      // first knot's unknown block (the drone's offset + k)
  double a;         // interpolation weight of knot + 1
  double height_m;  // the GD's antenna z
  double sigma_m;
  double slant_m;   // less the NLoS bias expected
};

struct DroneBlock {
  std::string id;
  int64_t t0_ns = 0, t1_ns = 0;
  size_t offset = 0;  // first knot's block index
  size_t knots = 0;
};

double robust_rho(double u, const AlgorithmParams& p) {
  return detail::robust_loss(u, p.robust_huber, p.robust_loss_scale);
}
double robust_w(double u, const AlgorithmParams& p) {
  return detail::robust_weight(u, p.robust_huber, p.robust_loss_scale);
}

}  // namespace

Eigen::Vector2d DroneDrift::at(int64_t t_ns) const {
  if (knots.empty()) return Eigen::Vector2d::Zero();
  const double u = ns_to_s(t_ns - t0_ns) / spacing_s;
  if (!(u > 0)) return knots.front();
  const auto k = static_cast<size_t>(u);
  if (k + 1 >= knots.size()) return knots.back();
  const double a = u - static_cast<double>(k);
  return (1 - a) * knots[k] + a * knots[k + 1];
}

Measurement DriftTrack::corrected(const Measurement& m, double gd_height_m) const {
  Measurement c = m;
  const auto it = drones.find(m.drone_id);
  if (it == drones.end()) return c;
  c.waypoint_m.head<2>() -= it->second.at(m.stamp_ns);
  c.ground_m = ground_distance_m(c.slant_m, c.waypoint_m.z(), gd_height_m);
  return c;
}

std::optional<DriftTrack> estimate_drift(std::span<const GdMeasurementsRef> gds, const DriftParams& p,
                                         std::span<const DriftFix> fixes) {
  if (!(p.correlation_s > 0) || !(p.knot_spacing_s > 0) || gds.empty()) return std::nullopt;
  const AlgorithmParams& ap0 = gds.front().params;
  const double sigma = rolling_sigma_m(ap0);
  if (!(sigma > 0)) return std::nullopt;
  const double phi = std::exp(-p.knot_spacing_s / p.correlation_s);
  // Within a knot interval the Gauss-Markov drift departs from the straight line between its ends
  // like a Brownian bridge of diffusion 2 sigma^2 / tau: mean variance sigma^2 spacing / (3 tau).
  const double sigma_lin = sigma * std::sqrt(p.knot_spacing_s / (3 * p.correlation_s));

  // GDs with a robust fit: the starting positions.
  std::vector<Eigen::Vector2d> start;
  std::vector<size_t> gd_of;  // index into `gds` per unknown GD block
  for (size_t j = 0; j < gds.size(); ++j) {
    const Result r = robust(gds[j].measurements, gds[j].params);
    if (const auto* e = std::get_if<Estimate>(&r)) {
      start.push_back(e->xy_m);
      gd_of.push_back(j);
    }
  }
  const size_t J = start.size();
  if (J < std::max<size_t>(p.min_gds, 1)) return std::nullopt;

  // The drones' time spans over the measurements in use.
  std::map<std::string, DroneBlock, std::less<>> drones;
  for (size_t b = 0; b < J; ++b) {
    const auto& g = gds[gd_of[b]];
    for (const Measurement& m : g.measurements) {
      if (!robust_usable(m, g.params)) continue;
      auto [it, fresh] = drones.try_emplace(m.drone_id, DroneBlock{m.drone_id, m.stamp_ns, m.stamp_ns});
      it->second.t0_ns = std::min(it->second.t0_ns, m.stamp_ns);
      it->second.t1_ns = std::max(it->second.t1_ns, m.stamp_ns);
    }
  }
  std::vector<const DriftFix*> used_fixes;
  for (const DriftFix& f : fixes) {
    const auto it = drones.find(f.drone_id);
    if (it == drones.end() || !f.drift_m.allFinite() || !(f.sigma_m > 0)) continue;
    it->second.t0_ns = std::min(it->second.t0_ns, f.stamp_ns);
    it->second.t1_ns = std::max(it->second.t1_ns, f.stamp_ns);
    used_fixes.push_back(&f);
  }
  size_t next_block = J;
  for (auto& [id, d] : drones) {
    d.offset = next_block;
    d.knots = static_cast<size_t>(std::floor(ns_to_s(d.t1_ns - d.t0_ns) / p.knot_spacing_s)) + 2;
    next_block += d.knots;
  }
  const auto n = static_cast<Eigen::Index>(2 * next_block);

  std::vector<Obs> obs;
  for (size_t b = 0; b < J; ++b) {
    const auto& g = gds[gd_of[b]];
    AlgorithmParams wp = g.params;
    wp.drift_corrected = true;
    wp.drift_sigma_xy_m = sigma_lin;
    for (const Measurement& m : g.measurements) {
      if (!robust_usable(m, g.params)) continue;
      const DroneBlock& d = drones.at(m.drone_id);
      const double u = ns_to_s(m.stamp_ns - d.t0_ns) / p.knot_spacing_s;
      const auto k = std::min(static_cast<size_t>(std::max(0.0, u)), d.knots - 2);
      obs.push_back({&m, b, d.offset + k, std::clamp(u - static_cast<double>(k), 0.0, 1.0),
                     g.params.gd_height_m, measurement_sigma_m(m, wp),
                     m.slant_m - range_error(m, g.params).bias_m});
    }
  }
  if (obs.size() < 3 * J) return std::nullopt;

  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  for (size_t b = 0; b < J; ++b) x.segment<2>(static_cast<Eigen::Index>(2 * b)) = start[b];

  const double prior0 = 1 / (sigma * sigma);
  const double prior_step = 1 / (sigma * sigma * (1 - phi * phi));
  auto seg = [](const Eigen::VectorXd& v, size_t block) {
    return v.segment<2>(static_cast<Eigen::Index>(2 * block));
  };
  auto residual = [&](const Obs& o, const Eigen::VectorXd& v, Eigen::Vector2d* u_out) {
    const Eigen::Vector2d d = (1 - o.a) * seg(v, o.knot) + o.a * seg(v, o.knot + 1);
    Eigen::Vector3d D = o.m->waypoint_m;
    D.head<2>() -= d + seg(v, o.gd);
    D.z() -= o.height_m;
    const double rho = std::max(D.norm(), 1e-9);
    if (u_out) *u_out = D.head<2>() / rho;
    return rho - o.slant_m;
  };
  struct Fix {
    size_t knot;
    double a, weight;
    Eigen::Vector2d drift_m;
  };
  std::vector<Fix> fix_obs;
  for (const DriftFix* f : used_fixes) {
    const DroneBlock& d = drones.at(f->drone_id);
    const double u = ns_to_s(f->stamp_ns - d.t0_ns) / p.knot_spacing_s;
    const auto k = std::min(static_cast<size_t>(std::max(0.0, u)), d.knots - 2);
    fix_obs.push_back({d.offset + k, std::clamp(u - static_cast<double>(k), 0.0, 1.0),
                       1 / (f->sigma_m * f->sigma_m), f->drift_m});
  }
  auto fix_residual = [&](const Fix& f, const Eigen::VectorXd& v) -> Eigen::Vector2d {
    return (1 - f.a) * seg(v, f.knot) + f.a * seg(v, f.knot + 1) - f.drift_m;
  };
  auto cost = [&](const Eigen::VectorXd& v) {
    double c = 0;
    for (const Fix& f : fix_obs) c += 0.5 * f.weight * fix_residual(f, v).squaredNorm();
    for (const Obs& o : obs) c += robust_rho(residual(o, v, nullptr) / o.sigma_m, ap0);
    for (const auto& [id, d] : drones) {
      c += 0.5 * prior0 * seg(v, d.offset).squaredNorm();
      for (size_t k = 0; k + 1 < d.knots; ++k)
        c += 0.5 * prior_step * (seg(v, d.offset + k + 1) - phi * seg(v, d.offset + k)).squaredNorm();
    }
    return c;
  };

  using Sparse = Eigen::SparseMatrix<double>;
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::VectorXd g(n);
  // Normal equations at v with the robust weights there: H (into trip) and gradient g.
  auto normal_equations = [&](const Eigen::VectorXd& v, bool robust_weights) {
    trip.clear();
    g.setZero();
    auto add = [&](size_t bi, size_t bj, const Eigen::Matrix2d& m) {
      for (int r = 0; r < 2; ++r)
        for (int c = 0; c < 2; ++c)
          if (m(r, c) != 0)
            trip.emplace_back(static_cast<int>(2 * bi) + r, static_cast<int>(2 * bj) + c, m(r, c));
    };
    for (const Obs& o : obs) {
      Eigen::Vector2d u;
      const double r = residual(o, v, &u);
      const double w = (robust_weights ? robust_w(r / o.sigma_m, ap0) : 1.0) / (o.sigma_m * o.sigma_m);
      // d r / d p = d r / d knot-sum = -u; the knots share it by (1 - a, a).
      const size_t blocks[3] = {o.gd, o.knot, o.knot + 1};
      const double coef[3] = {-1.0, -(1 - o.a), -o.a};
      const Eigen::Matrix2d uu = u * u.transpose();
      for (int i = 0; i < 3; ++i) {
        g.segment<2>(static_cast<Eigen::Index>(2 * blocks[i])) += w * r * coef[i] * u;
        for (int j = 0; j < 3; ++j) add(blocks[i], blocks[j], w * coef[i] * coef[j] * uu);
      }
    }
    const Eigen::Matrix2d I = Eigen::Matrix2d::Identity();
    for (const Fix& f : fix_obs) {
      const Eigen::Vector2d e = fix_residual(f, v);
      const size_t blocks[2] = {f.knot, f.knot + 1};
      const double coef[2] = {1 - f.a, f.a};
      for (int i = 0; i < 2; ++i) {
        g.segment<2>(static_cast<Eigen::Index>(2 * blocks[i])) += f.weight * coef[i] * e;
        for (int j = 0; j < 2; ++j) add(blocks[i], blocks[j], f.weight * coef[i] * coef[j] * I);
      }
    }
    for (const auto& [id, d] : drones) {
      add(d.offset, d.offset, prior0 * I);
      g.segment<2>(static_cast<Eigen::Index>(2 * d.offset)) += prior0 * seg(v, d.offset);
      for (size_t k = 0; k + 1 < d.knots; ++k) {
        const size_t a = d.offset + k, b = a + 1;
        const Eigen::Vector2d e = seg(v, b) - phi * seg(v, a);
        add(a, a, prior_step * phi * phi * I);
        add(a, b, -prior_step * phi * I);
        add(b, a, -prior_step * phi * I);
        add(b, b, prior_step * I);
        g.segment<2>(static_cast<Eigen::Index>(2 * a)) += -prior_step * phi * e;
        g.segment<2>(static_cast<Eigen::Index>(2 * b)) += prior_step * e;
      }
    }
    Sparse H(n, n);
    H.setFromTriplets(trip.begin(), trip.end());
    return H;
  };

  DriftTrack out;
  double c0 = cost(x);
  Eigen::SimplicialLDLT<Sparse> ldlt;
  bool converged = false;
  int it = 0;
  for (; it < p.max_iterations; ++it) {
    const Sparse H = normal_equations(x, true);
    if (it == 0) ldlt.analyzePattern(H);
    ldlt.factorize(H);
    if (ldlt.info() != Eigen::Success) return std::nullopt;
    const Eigen::VectorXd step = ldlt.solve(-g);
    if (!step.allFinite()) return std::nullopt;
    double alpha = 1;
    bool decreased = false;
    Eigen::VectorXd next;
    double c1 = c0;
    for (int k = 0; k < 30; ++k, alpha /= 2) {
      next = x + alpha * step;
      c1 = cost(next);
      if (c1 <= c0) {
        decreased = true;
        break;
      }
    }
    if (!decreased) {
      converged = true;
      break;
    }
    const double moved = (alpha * step).cwiseAbs().maxCoeff();
    x = next;
    c0 = c1;
    if (moved < 1e-6) {
      converged = true;
      break;
    }
  }
  if (!converged || !x.allFinite()) return std::nullopt;

  // Marginal covariance of each GD: its 2x2 block of H^-1 (final robust weights); the conditional
  // one (drift known) is the inverse of its own block of H.
  const Sparse H = normal_equations(x, true);
  ldlt.factorize(H);
  if (ldlt.info() != Eigen::Success) return std::nullopt;
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(2 * J));
  for (Eigen::Index c = 0; c < E.cols(); ++c) E(c, c) = 1;
  const Eigen::MatrixXd Hinv_cols = ldlt.solve(E);
  const Eigen::MatrixXd Hd(H.topLeftCorner(static_cast<Eigen::Index>(2 * J), static_cast<Eigen::Index>(2 * J)));

  double rss = 0;
  for (const Obs& o : obs) rss += std::pow(residual(o, x, nullptr), 2);
  for (size_t b = 0; b < J; ++b) {
    const auto i = static_cast<Eigen::Index>(2 * b);
    GdDrift gdr;
    gdr.xy_m = x.segment<2>(i);
    gdr.marginal_cov_m2 = Hinv_cols.block<2, 2>(i, i);
    gdr.marginal_cov_m2 = 0.5 * (gdr.marginal_cov_m2 + gdr.marginal_cov_m2.transpose()).eval();
    const Eigen::Matrix2d conditional = Eigen::Matrix2d(Hd.block<2, 2>(i, i)).inverse();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(gdr.marginal_cov_m2 - conditional);
    const Eigen::Vector2d lambda = eig.eigenvalues().cwiseMax(0.0);
    gdr.common_cov_m2 = eig.eigenvectors() * lambda.asDiagonal() * eig.eigenvectors().transpose();
    for (const Obs& o : obs) gdr.measurements += o.gd == b ? 1 : 0;
    out.gds.emplace(std::string(gds[gd_of[b]].gd_id), gdr);
  }
  for (const auto& [id, d] : drones) {
    DroneDrift dd;
    dd.t0_ns = d.t0_ns;
    dd.spacing_s = p.knot_spacing_s;
    for (size_t k = 0; k < d.knots; ++k) dd.knots.push_back(seg(x, d.offset + k));
    out.drones.emplace(id, std::move(dd));
  }
  out.sigma_lin_m = sigma_lin;
  out.measurements = obs.size();
  out.fixes = fix_obs.size();
  out.iterations = it + 1;
  out.rms_residual_m = std::sqrt(rss / static_cast<double>(obs.size()));
  return out;
}

}  // namespace uavloc::localization
