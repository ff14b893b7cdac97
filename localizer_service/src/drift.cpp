#include "uavloc/localization/drift.hpp"

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <tuple>

#include "fit_common.hpp"
#include "uavloc/localization/robust.hpp"
#include "uavloc/runtime/clock.hpp"

namespace uavloc::localization {
namespace {

using Sparse = Eigen::SparseMatrix<double>;

struct Obs {
  const Measurement* m;
  size_t gd;        // index into the unknowns' GD blocks
  size_t knot;      // first knot's unknown block (the drone's offset + k)
  double a;         // interpolation weight of knot + 1
  double height_m;  // the GD's antenna z
  double var0_m2;   // slant variance without the horizontal waypoint error
  double g2;        // (ground / slant)^2: how a horizontal waypoint error projects on the slant
  double slant_m;   // less the NLoS bias expected
  size_t slow;      // the drone's constant GPS offset block
  // The unknown blocks the slant depends on (the GD's position, the two knots around the stamp, the
  // drone's offset: all enter as waypoint - them) and d r / d block = coef * u, u from residual().
  std::array<size_t, 4> blocks() const { return {gd, knot, knot + 1, slow}; }
  std::array<double, 4> coefs() const { return {-1.0, -(1 - a), -a, -1.0}; }
};

// A ground reference sample: reported - takeoff point = d(t) + c_ref + white.
struct GroundObs {
  size_t ref;   // the reference's placement block
  size_t knot;
  double a;
  Eigen::Vector2d offset_m;
  size_t slow;
};

struct DroneBlock {
  std::string id;
  int64_t t0_ns = 0, t1_ns = 0;
  size_t offset = 0;  // first knot's block index
  size_t knots = 0;
  size_t slow = 0;    // the constant GPS offset's block
};

// The GPS model in the fit's terms.
// ss: the prior sigma of the drone's constant offset (learnt only where a reference observes it).
struct Theta {
  double sgm, tau, sw, ss;
  auto key() const { return std::make_tuple(sgm, tau, sw, ss); }
};

struct FitResult {
  Eigen::VectorXd x;
  double cost = 0;
  double log_evidence = -std::numeric_limits<double>::infinity();
  bool converged = false;
  int iterations = 0;
};

auto seg(const Eigen::VectorXd& v, size_t block) { return v.segment<2>(static_cast<Eigen::Index>(2 * block)); }

// The joint problem: fixed data and layout; fit() for one GPS model.
class Problem {
 public:
  size_t J = 0;  // GD blocks [0, J)
  size_t R = 0;  // reference placement blocks [J, J + R)
  std::map<std::string, DroneBlock, std::less<>> drones;
  std::vector<Obs> obs;
  std::vector<GroundObs> gobs;
  std::vector<double> survey_w;  // per reference: 1 / survey_sigma^2
  AlgorithmParams ap;
  double knot_spacing_s = 2;
  int max_iterations = 30;
  Eigen::Index n = 0;
  // Per-GD range bias unknowns (the module's constant offset) at [bias0, bias0 + J) with a prior
  // of weight bias_w = 1 / range_bias_sigma^2; bias_w 0: not modelled.
  double bias_w = 0;
  Eigen::Index bias0 = 0;
  double bias(const Eigen::VectorXd& v, size_t gd) const {
    return bias_w > 0 ? v(bias0 + static_cast<Eigen::Index>(gd)) : 0.0;
  }
  // Each drone's constant GPS offset beside the Gauss-Markov knots (a bias, the slow part of a walk
  // or of a drift of tau of minutes): what the ranges cannot see (they see the drift change within
  // a GD's window), with a prior of sigma Theta::ss (Weights::slow_w); the ground references pin it.

  // Per-axis horizontal waypoint error left per measurement after the correction: the drift's
  // departure from the straight line within a knot interval (Brownian bridge, mean variance
  // sigma^2 spacing / (3 tau), at most sigma^2) plus the white part.
  double sigma_xy(const Theta& t) const {
    const double lin2 = t.sgm * t.sgm * std::min(1.0, knot_spacing_s / (3 * t.tau));
    return std::sqrt(lin2 + t.sw * t.sw);
  }

  // The drift's innovations between knots take a Huber loss beyond kStepHuber sigmas: a step in
  // the GPS error (a satellite change) is a jump the fit can place, not evidence against the model.
  static constexpr double kStepHuber = 3.0;
  static double step_rho(double u) { return detail::robust_loss(u, true, kStepHuber); }
  static double step_w(double u) { return detail::robust_weight(u, true, kStepHuber); }

  double rho(double u) const { return detail::robust_loss(u, ap.robust_huber, ap.robust_loss_scale); }
  double wgt(double u) const { return detail::robust_weight(u, ap.robust_huber, ap.robust_loss_scale); }

  // The slant residual; u_out: d r / d (drone drift + GD position) = -u_out.
  double residual(const Obs& o, const Eigen::VectorXd& v, Eigen::Vector2d* u_out) const {
    const Eigen::Vector2d d = (1 - o.a) * seg(v, o.knot) + o.a * seg(v, o.knot + 1) + seg(v, o.slow);
    Eigen::Vector3d D = o.m->waypoint_m;
    D.head<2>() -= d + seg(v, o.gd);
    D.z() -= o.height_m;
    const double r = std::max(D.norm(), 1e-9);
    if (u_out) *u_out = D.head<2>() / r;
    return r + bias(v, o.gd) - o.slant_m;
  }
  Eigen::Vector2d ground_residual(const GroundObs& g, const Eigen::VectorXd& v) const {
    return (1 - g.a) * seg(v, g.knot) + g.a * seg(v, g.knot + 1) + seg(v, g.slow) + seg(v, J + g.ref) - g.offset_m;
  }

  struct Weights {
    std::vector<double> sig;  // per range observation
    double ground_w = 0, prior0 = 0, prior_step = 0, phi = 0, slow_w = 0;
  };
  Weights weights(const Theta& t) const {
    Weights w;
    const double sxy = sigma_xy(t);
    w.sig.resize(obs.size());
    for (size_t i = 0; i < obs.size(); ++i) w.sig[i] = std::sqrt(obs[i].var0_m2 + sxy * sxy * obs[i].g2);
    w.ground_w = 1 / (t.sw * t.sw);
    w.phi = std::exp(-knot_spacing_s / t.tau);
    w.prior0 = 1 / (t.sgm * t.sgm);
    w.prior_step = 1 / (t.sgm * t.sgm * (1 - w.phi * w.phi));
    w.slow_w = 1 / (t.ss * t.ss);
    return w;
  }

  double cost(const Eigen::VectorXd& v, const Weights& w) const {
    double c = 0;
    for (size_t i = 0; i < obs.size(); ++i) c += rho(residual(obs[i], v, nullptr) / w.sig[i]);
    for (const GroundObs& g : gobs) c += 0.5 * w.ground_w * ground_residual(g, v).squaredNorm();
    for (size_t r = 0; r < R; ++r) c += 0.5 * survey_w[r] * seg(v, J + r).squaredNorm();
    for (size_t b = 0; b < J; ++b) c += 0.5 * bias_w * bias(v, b) * bias(v, b);
    for (const auto& [id, d] : drones)
      c += 0.5 * w.slow_w * seg(v, d.slow).squaredNorm();
    const double sq = std::sqrt(w.prior_step);
    for (const auto& [id, d] : drones) {
      c += 0.5 * w.prior0 * seg(v, d.offset).squaredNorm();
      for (size_t k = 0; k + 1 < d.knots; ++k)
        c += step_rho(sq * (seg(v, d.offset + k + 1) - w.phi * seg(v, d.offset + k)).norm());
    }
    return c;
  }

  // Gauss-Newton normal equations at v with the robust weights there: H and gradient g.
  Sparse normal_equations(const Eigen::VectorXd& v, const Weights& w, Eigen::VectorXd& g) const {
    std::vector<Eigen::Triplet<double>> trip;
    trip.reserve(obs.size() * 36 + gobs.size() * 36);
    g.setZero(n);
    auto add = [&](size_t bi, size_t bj, const Eigen::Matrix2d& m) {
      for (int r = 0; r < 2; ++r)
        for (int c = 0; c < 2; ++c)
          if (m(r, c) != 0)
            trip.emplace_back(static_cast<int>(2 * bi) + r, static_cast<int>(2 * bj) + c, m(r, c));
    };
    for (size_t i = 0; i < obs.size(); ++i) {
      const Obs& o = obs[i];
      Eigen::Vector2d u;
      const double r = residual(o, v, &u);
      const double wi = wgt(r / w.sig[i]) / (w.sig[i] * w.sig[i]);
      // d r / d p = d r / d knot-sum = -u; the knots share it by (1 - a, a).
      const auto blocks = o.blocks();
      const auto coef = o.coefs();
      const Eigen::Matrix2d uu = u * u.transpose();
      for (int a = 0; a < 4; ++a) {
        g.segment<2>(static_cast<Eigen::Index>(2 * blocks[a])) += wi * r * coef[a] * u;
        for (int b = 0; b < 4; ++b) add(blocks[a], blocks[b], wi * coef[a] * coef[b] * uu);
      }
      if (bias_w > 0) {  // d r / d b = 1
        const auto ib = bias0 + static_cast<Eigen::Index>(o.gd);
        g(ib) += wi * r;
        trip.emplace_back(static_cast<int>(ib), static_cast<int>(ib), wi);
        for (int a = 0; a < 4; ++a)
          for (int c = 0; c < 2; ++c) {
            const double h = wi * coef[a] * u(c);
            const int col = static_cast<int>(2 * blocks[a]) + c;
            trip.emplace_back(static_cast<int>(ib), col, h);
            trip.emplace_back(col, static_cast<int>(ib), h);
          }
      }
    }
    const Eigen::Matrix2d I = Eigen::Matrix2d::Identity();
    for (const GroundObs& go : gobs) {
      const Eigen::Vector2d e = ground_residual(go, v);
      const size_t blocks[4] = {go.knot, go.knot + 1, J + go.ref, go.slow};
      const double coef[4] = {1 - go.a, go.a, 1.0, 1.0};
      for (int a = 0; a < 4; ++a) {
        g.segment<2>(static_cast<Eigen::Index>(2 * blocks[a])) += w.ground_w * coef[a] * e;
        for (int b = 0; b < 4; ++b) add(blocks[a], blocks[b], w.ground_w * coef[a] * coef[b] * I);
      }
    }
    for (size_t r = 0; r < R; ++r) {
      add(J + r, J + r, survey_w[r] * I);
      g.segment<2>(static_cast<Eigen::Index>(2 * (J + r))) += survey_w[r] * seg(v, J + r);
    }
    for (size_t b = 0; b < J && bias_w > 0; ++b) {
      const auto ib = bias0 + static_cast<Eigen::Index>(b);
      trip.emplace_back(static_cast<int>(ib), static_cast<int>(ib), bias_w);
      g(ib) += bias_w * v(ib);
    }
    for (const auto& [id, d] : drones) {
      add(d.slow, d.slow, w.slow_w * I);
      g.segment<2>(static_cast<Eigen::Index>(2 * d.slow)) += w.slow_w * seg(v, d.slow);
    }
    for (const auto& [id, d] : drones) {
      add(d.offset, d.offset, w.prior0 * I);
      g.segment<2>(static_cast<Eigen::Index>(2 * d.offset)) += w.prior0 * seg(v, d.offset);
      for (size_t k = 0; k + 1 < d.knots; ++k) {
        const size_t a = d.offset + k, b = a + 1;
        const Eigen::Vector2d e = seg(v, b) - w.phi * seg(v, a);
        const double ps = w.prior_step * step_w(std::sqrt(w.prior_step) * e.norm());
        add(a, a, ps * w.phi * w.phi * I);
        add(a, b, -ps * w.phi * I);
        add(b, a, -ps * w.phi * I);
        add(b, b, ps * I);
        g.segment<2>(static_cast<Eigen::Index>(2 * a)) += -ps * w.phi * e;
        g.segment<2>(static_cast<Eigen::Index>(2 * b)) += ps * e;
      }
    }
    Sparse H(n, n);
    H.setFromTriplets(trip.begin(), trip.end());
    return H;
  }

  // J^T W s: how every unknown answers a range scale (each slant s_i (1 + k) times the true one).
  Eigen::VectorXd range_scale_gradient(const Eigen::VectorXd& v, const Weights& w) const {
    Eigen::VectorXd out = Eigen::VectorXd::Zero(n);
    for (size_t i = 0; i < obs.size(); ++i) {
      const Obs& o = obs[i];
      Eigen::Vector2d u;
      const double r = residual(o, v, &u);
      const double wi = wgt(r / w.sig[i]) / (w.sig[i] * w.sig[i]) * o.slant_m;
      const auto blocks = o.blocks();
      const auto coef = o.coefs();
      for (int a = 0; a < 4; ++a) out.segment<2>(static_cast<Eigen::Index>(2 * blocks[a])) += wi * coef[a] * u;
      if (bias_w > 0) out(bias0 + static_cast<Eigen::Index>(o.gd)) += wi;
    }
    return out;
  }

  // Damped Gauss-Newton (step halving) from x0 under GPS model t; the Laplace evidence at the end.
  FitResult fit(const Theta& t, const Eigen::VectorXd& x0) const {
    const Weights w = weights(t);
    FitResult out;
    out.x = x0;
    double c0 = cost(out.x, w);
    Eigen::SimplicialLDLT<Sparse> ldlt;
    Eigen::VectorXd g;
    for (; out.iterations < max_iterations; ++out.iterations) {
      const Sparse H = normal_equations(out.x, w, g);
      if (out.iterations == 0) ldlt.analyzePattern(H);
      ldlt.factorize(H);
      if (ldlt.info() != Eigen::Success) return out;
      const Eigen::VectorXd step = ldlt.solve(-g);
      if (!step.allFinite()) return out;
      double alpha = 1;
      bool decreased = false;
      Eigen::VectorXd next;
      double c1 = c0;
      for (int k = 0; k < 30; ++k, alpha /= 2) {
        next = out.x + alpha * step;
        c1 = cost(next, w);
        if (c1 <= c0) {
          decreased = true;
          break;
        }
      }
      if (!decreased) {
        out.converged = true;
        break;
      }
      const double moved = (alpha * step).cwiseAbs().maxCoeff();
      const double gained = c0 - c1;
      out.x = next;
      c0 = c1;
      // Converged: a micrometre step, or (IRLS converges linearly) a cost that no longer moves.
      if (moved < 1e-6 || gained < 1e-10 * (1 + c0)) {
        out.converged = true;
        break;
      }
    }
    out.cost = c0;
    if (!out.converged || !out.x.allFinite()) return out;
    // Laplace: log Z = -C(x*) - sum log sigma_i (range and ground likelihood normalisers)
    //                 + 1/2 log det P_prior(knots) - 1/2 log det H, constants dropped.
    const Sparse H = normal_equations(out.x, w, g);
    ldlt.factorize(H);
    if (ldlt.info() != Eigen::Success) {
      out.converged = false;
      return out;
    }
    const double logdet_h = ldlt.vectorD().array().log().sum();
    double z = -out.cost - 0.5 * logdet_h;
    for (double s : w.sig) z -= std::log(s);
    z -= 2.0 * static_cast<double>(gobs.size()) * std::log(t.sw);
    for (const auto& [id, d] : drones)
      z += std::log(w.prior0) + static_cast<double>(d.knots - 1) * std::log(w.prior_step) +
           std::log(w.slow_w);  // each a 2-axis Gaussian prior's normaliser: 2 x 1/2 log weight
    out.log_evidence = std::isfinite(z) ? z : -std::numeric_limits<double>::infinity();
    return out;
  }
};

std::string fmt_model(const GpsModel& m) {
  return detail::format("GPS model drift %.2f m tau %.0f s, white %.2f m, constant offset %.2f m",
                        m.drift_sigma_m, m.correlation_s, m.white_sigma_m, m.slow_sigma_m);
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
                                         std::span<const GroundReference> references, std::string* why_not,
                                         const GpsModel* start_model) {
  auto fail = [&](std::string why) -> std::optional<DriftTrack> {
    if (why_not) *why_not = std::move(why);
    return std::nullopt;
  };
  if (!(p.correlation_s > 0)) return fail("off (drift_correlation_s 0)");
  if (!(p.knot_spacing_s > 0) || gds.empty()) return fail("no GDs");
  const AlgorithmParams& ap0 = gds.front().params;
  const double sigma_cfg = rolling_sigma_m(ap0);
  if (!(sigma_cfg > 0)) return fail("no GPS accuracy (gamma_d) known");

  Problem P;
  P.ap = ap0;
  P.knot_spacing_s = p.knot_spacing_s;
  P.max_iterations = p.max_iterations;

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
  P.J = start.size();
  if (P.J < std::max<size_t>(p.min_gds, 1))
    return fail(detail::format("%zu GDs localizable by robust, needs %zu", P.J, std::max<size_t>(p.min_gds, 1)));

  // The drones' time spans over the measurements in use.
  for (size_t b = 0; b < P.J; ++b) {
    const auto& g = gds[gd_of[b]];
    for (const Measurement& m : g.measurements) {
      if (!robust_usable(m, g.params)) continue;
      auto [it, fresh] = P.drones.try_emplace(m.drone_id, DroneBlock{m.drone_id, m.stamp_ns, m.stamp_ns});
      it->second.t0_ns = std::min(it->second.t0_ns, m.stamp_ns);
      it->second.t1_ns = std::max(it->second.t1_ns, m.stamp_ns);
    }
  }

  // The references: each one's mean offset judged against the configured GPS model (the ranges
  // cannot tell the drift's absolute level, so a learnt one cannot judge it). A drone's references
  // that all fail are a launch elsewhere; one failing while another fits is kept when a GPS three
  // times worse would explain it (the drift grew during the flight), else it is a landing elsewhere.
  std::vector<ReferenceCheck> checks;
  std::vector<const GroundReference*> used_refs;
  {
    std::map<std::string, std::vector<size_t>, std::less<>> by_drone;
    for (const GroundReference& r : references) {
      ReferenceCheck c;
      c.drone_id = r.drone_id;
      c.phase = r.phase;
      Eigen::Vector2d sum = Eigen::Vector2d::Zero();
      for (const auto& [t, xy] : r.samples)
        if (xy.allFinite()) {
          sum += xy;
          ++c.samples;
        }
      checks.push_back(c);
      if (c.samples == 0 || !(r.survey_sigma_m > 0)) {
        checks.back().why = "no usable samples";
        continue;
      }
      if (P.drones.find(r.drone_id) == P.drones.end()) {
        checks.back().why = "drone without measurements";
        continue;
      }
      checks.back().mean_m = sum / static_cast<double>(c.samples);
      double var = 0;
      for (const auto& [t, xy] : r.samples)
        if (xy.allFinite()) var += (xy - checks.back().mean_m).squaredNorm();
      var = c.samples > 1 ? var / (2.0 * static_cast<double>(c.samples - 1)) : 0;  // per axis
      const double s2 = sigma_cfg * sigma_cfg + var / static_cast<double>(c.samples) +
                        r.survey_sigma_m * r.survey_sigma_m;
      checks.back().chi2 = checks.back().mean_m.squaredNorm() / s2;
      by_drone[r.drone_id].push_back(checks.size() - 1);
    }
    for (auto& [id, idx] : by_drone) {
      const bool any_fits = std::any_of(idx.begin(), idx.end(), [&](size_t i) { return checks[i].chi2 <= kReferenceChi2; });
      for (size_t i : idx) {
        ReferenceCheck& c = checks[i];
        const double off = c.mean_m.norm();
        if (c.chi2 <= kReferenceChi2) {
          c.used = true;
        } else if (!any_fits) {
          c.why = detail::format("launch elsewhere: on the ground %.2f m from the take-off point, beyond "
                                 "the GPS model (chi2 %.0f)", off, c.chi2);
        } else if (c.chi2 <= 9 * kReferenceChi2) {
          c.used = true;  // within a 3x worse GPS: drift that grew
        } else {
          c.why = detail::format("%s elsewhere: %.2f m from the take-off point while the other "
                                 "reference fits", c.phase == "after landing" ? "landing" : "standing",
                                 off);
        }
      }
    }
    for (size_t i = 0; i < references.size(); ++i)
      if (checks[i].used) used_refs.push_back(&references[i]);
  }
  P.R = used_refs.size();
  for (const GroundReference* r : used_refs) {
    DroneBlock& d = P.drones.at(r->drone_id);
    for (const auto& [t, xy] : r->samples) {
      if (!xy.allFinite()) continue;
      d.t0_ns = std::min(d.t0_ns, t);
      d.t1_ns = std::max(d.t1_ns, t);
    }
    P.survey_w.push_back(1 / (r->survey_sigma_m * r->survey_sigma_m));
  }
  size_t next_block = P.J + P.R;
  for (auto& [id, d] : P.drones) {
    d.offset = next_block;
    d.knots = static_cast<size_t>(std::floor(ns_to_s(d.t1_ns - d.t0_ns) / p.knot_spacing_s)) + 2;
    d.slow = d.offset + d.knots;
    next_block += d.knots + 1;
  }
  P.bias0 = static_cast<Eigen::Index>(2 * next_block);
  if (ap0.range_bias_sigma_m > 0) P.bias_w = 1 / (ap0.range_bias_sigma_m * ap0.range_bias_sigma_m);
  P.n = P.bias0 + (P.bias_w > 0 ? static_cast<Eigen::Index>(P.J) : 0);
  auto knot_of = [&](const DroneBlock& d, int64_t t, double* a) {
    const double u = ns_to_s(t - d.t0_ns) / p.knot_spacing_s;
    const auto k = std::min(static_cast<size_t>(std::max(0.0, u)), d.knots - 2);
    *a = std::clamp(u - static_cast<double>(k), 0.0, 1.0);
    return d.offset + k;
  };

  for (size_t b = 0; b < P.J; ++b) {
    const auto& g = gds[gd_of[b]];
    AlgorithmParams wp = g.params;
    wp.drift_corrected = true;
    wp.drift_sigma_xy_m = 0;
    for (const Measurement& m : g.measurements) {
      if (!robust_usable(m, g.params)) continue;
      const DroneBlock& d = P.drones.at(m.drone_id);
      double a = 0;
      const size_t knot = knot_of(d, m.stamp_ns, &a);
      const double s0 = measurement_sigma_m(m, wp);
      const double gs = m.ground_m / std::max(m.slant_m, 1e-6);
      P.obs.push_back({&m, b, knot, a, g.params.gd_height_m, s0 * s0, gs * gs,
                       m.slant_m - range_error(m, g.params).bias_m, d.slow});
    }
  }
  if (P.obs.size() < 3 * P.J) return fail("too few usable measurements");
  for (size_t r = 0; r < used_refs.size(); ++r) {
    const DroneBlock& d = P.drones.at(used_refs[r]->drone_id);
    for (const auto& [t, xy] : used_refs[r]->samples) {
      if (!xy.allFinite()) continue;
      double a = 0;
      const size_t knot = knot_of(d, t, &a);
      P.gobs.push_back({r, knot, a, xy, d.slow});
    }
  }

  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(P.n);
  for (size_t b = 0; b < P.J; ++b) x0.segment<2>(static_cast<Eigen::Index>(2 * b)) = start[b];

  // The GPS model: the evidence's coordinate search over a grid around the configured one.
  const double tau_cfg = p.correlation_s;
  const std::vector<double> sgm_grid = {0.03, 0.1, 0.2, 0.35, 0.5, 0.7, 1, 1.4, 2, 3};
  const std::vector<double> tau_grid = {1.0 / 6, 1.0 / 3, 1, 2, 4, 10, 30};
  const std::vector<double> sw_grid = {0.02, 0.05, 0.1, 0.2, 0.35, 0.5, 0.7, 1, 1.4, 2};
  // The constant offset's level: the configured GPS level unless a reference observes the offset.
  // Only then can the evidence weigh it (without one, the offset is the scene's translation, which
  // nothing observes); a Gauss-Markov drift's reference then tells the offset is small, while a
  // bias or a walk needs the full level.
  const std::vector<double> ss_grid = {0.1, 0.3, 1};
  Theta best{sigma_cfg, tau_cfg, 0.05 * sigma_cfg, sigma_cfg};
  if (start_model && start_model->drift_sigma_m > 0 && start_model->correlation_s > 0 &&
      start_model->white_sigma_m > 0)
    best = {start_model->drift_sigma_m, start_model->correlation_s, start_model->white_sigma_m,
            P.R > 0 && start_model->slow_sigma_m > 0 ? start_model->slow_sigma_m : sigma_cfg};
  std::map<std::tuple<double, double, double, double>, FitResult> tried;
  static const bool debug = std::getenv("UAVLOC_DRIFT_DEBUG") != nullptr;
  auto evaluate = [&](const Theta& t, const Eigen::VectorXd& from) -> const FitResult& {
    auto it = tried.find(t.key());
    if (it == tried.end()) {
      it = tried.emplace(t.key(), P.fit(t, from)).first;
      if (debug)
        std::fprintf(stderr, "drift model: gm %.3f tau %.1f white %.3f offset %.3f: log Z %.2f%s (%d it)\n",
                     t.sgm, t.tau, t.sw, t.ss, it->second.log_evidence,
                     it->second.converged ? "" : " not converged", it->second.iterations);
    }
    return it->second;
  };
  FitResult best_fit = evaluate(best, x0);
  if (!best_fit.converged) {
    // From the per-GD fits the configured model must converge; if not, nothing else is trusted.
    Theta cfg{sigma_cfg, tau_cfg, 0.05 * sigma_cfg, sigma_cfg};
    best = cfg;
    best_fit = evaluate(cfg, x0);
    if (!best_fit.converged) return fail("the joint fit did not converge");
  }
  if (p.learn) {
    // A coarse grid over the two levels first (drift and white trade against each other: a
    // coordinate search from one end can stop on the wrong ridge), then coordinate refinement.
    {
      const Eigen::VectorXd from = best_fit.x;
      Theta coarse_best = best;
      for (double fg : {0.03, 0.2, 0.5, 1.0, 2.0})
        for (double fw : {0.05, 0.2, 0.5, 1.0}) {
          const Theta t{fg * sigma_cfg, best.tau, fw * sigma_cfg, best.ss};
          const FitResult& r = evaluate(t, from);
          if (r.converged && r.log_evidence > best_fit.log_evidence + 1e-9) {
            best_fit = r;
            coarse_best = t;
          }
        }
      best = coarse_best;
    }
    for (int round = 0; round < 2; ++round) {
      bool moved = false;
      const int axes = P.R > 0 ? 4 : 3;
      for (int axis = 0; axis < axes; ++axis) {
        const std::vector<double>& grid =
            axis == 0 ? sgm_grid : axis == 1 ? tau_grid : axis == 2 ? sw_grid : ss_grid;
        const Eigen::VectorXd from = best_fit.x;
        Theta axis_best = best;
        for (double f : grid) {
          Theta t = best;
          if (axis == 0) t.sgm = f * sigma_cfg;
          if (axis == 1) t.tau = f * tau_cfg;
          if (axis == 2) t.sw = f * sigma_cfg;
          if (axis == 3) t.ss = f * sigma_cfg;
          const FitResult& r = evaluate(t, from);
          if (r.converged && r.log_evidence > best_fit.log_evidence + 1e-9) {
            best_fit = r;
            axis_best = t;
            moved = true;
          }
        }
        best = axis_best;
      }
      if (!moved) break;
    }
  }

  // The model check: whitened residuals the model explains (robust-weighted chi-square per
  // measurement near 1; far above, the model is wrong and its covariance would lie).
  const Problem::Weights w = P.weights(best);
  const Eigen::VectorXd& x = best_fit.x;
  double chi2 = 0, rss = 0;
  for (size_t i = 0; i < P.obs.size(); ++i) {
    const double r = P.residual(P.obs[i], x, nullptr);
    const double u = r / w.sig[i];
    chi2 += P.wgt(u) * u * u;
    rss += r * r;
  }
  chi2 /= static_cast<double>(P.obs.size());
  if (chi2 > 4)
    return fail(detail::format("the joint model does not explain the ranges (chi2 %.1f per measurement "
                               "under the best %s)", chi2, fmt_model({best.sgm, best.tau, best.sw, best.ss}).c_str()));

  // Covariance: at the learnt model with the drift's level at least the configured one, and at
  // least what a slow drift of that level (tau = the flight's length) would give. The ranges observe
  // how the drift changes within a GD's window, not its level nor its slow part: a drift of tau of
  // minutes, or a walk, looks small and fast to the evidence while it moves a whole region of the
  // scene between the references. Per GD the larger of the two common uncertainties is kept.
  struct Cov {
    Eigen::Matrix2d marginal, common;
  };
  auto covariances = [&](const Theta& t) -> std::optional<std::vector<Cov>> {
    const Problem::Weights wc = P.weights(t);
    Eigen::VectorXd g;
    const Sparse H = P.normal_equations(x, wc, g);
    Eigen::SimplicialLDLT<Sparse> ldlt;
    ldlt.compute(H);
    if (ldlt.info() != Eigen::Success) return std::nullopt;
    Eigen::MatrixXd E = Eigen::MatrixXd::Zero(P.n, static_cast<Eigen::Index>(2 * P.J));
    for (Eigen::Index c = 0; c < E.cols(); ++c) E(c, c) = 1;
    const Eigen::MatrixXd Hinv_cols = ldlt.solve(E);
    std::vector<Cov> out(P.J);
    for (size_t b = 0; b < P.J; ++b) {
      const auto i = static_cast<Eigen::Index>(2 * b);
      Eigen::Matrix2d marginal = Hinv_cols.block<2, 2>(i, i);
      marginal = 0.5 * (marginal + marginal.transpose()).eval();
      // Conditional on the drift (and the other GDs), marginal over this GD's own range bias.
      Eigen::Matrix3d Hb = Eigen::Matrix3d::Identity();
      for (int r = 0; r < 2; ++r)
        for (int c = 0; c < 2; ++c) Hb(r, c) = H.coeff(i + r, i + c);
      if (P.bias_w > 0) {
        const auto ib = P.bias0 + static_cast<Eigen::Index>(b);
        Hb(2, 2) = H.coeff(ib, ib);
        Hb(2, 0) = Hb(0, 2) = H.coeff(ib, i);
        Hb(2, 1) = Hb(1, 2) = H.coeff(ib, i + 1);
      }
      const Eigen::Matrix2d conditional = Eigen::Matrix3d(Hb.inverse()).topLeftCorner<2, 2>();
      out[b] = {marginal, detail::psd_part(marginal - conditional)};
    }
    // A range scale k (not estimated: a fit of it absorbs other range-dependent errors) moves the
    // joint solution by k H^-1 J^T W s, through the drift too: each GD's share of that motion enters
    // its common uncertainty with the scale's sigma.
    if (P.ap.range_scale_sigma > 0) {
      const Eigen::VectorXd shift = ldlt.solve(P.range_scale_gradient(x, wc));
      const double sk2 = P.ap.range_scale_sigma * P.ap.range_scale_sigma;
      for (size_t b = 0; b < P.J; ++b) {
        const Eigen::Vector2d d = shift.segment<2>(static_cast<Eigen::Index>(2 * b));
        out[b].common += sk2 * d * d.transpose();  // (the marginal stays the model's bound)
      }
    }
    return out;
  };
  // The offset's level too stays the configured one for the covariance: a learnt small offset
  // sharpens the estimate, but three levels on one or two references are no measurement of it.
  Theta cov_model = best;
  cov_model.sgm = std::max(best.sgm, sigma_cfg);
  cov_model.ss = std::max(best.ss, sigma_cfg);
  auto covs = covariances(cov_model);
  if (!covs) return fail("singular joint normal equations");
  double flight_s = 0;
  for (const auto& [id, d] : P.drones) flight_s = std::max(flight_s, ns_to_s(d.t1_ns - d.t0_ns));
  if (flight_s > cov_model.tau) {
    Theta slow = cov_model;
    slow.tau = flight_s;
    if (const auto slow_covs = covariances(slow))
      for (size_t b = 0; b < P.J; ++b)
        if ((*slow_covs)[b].common.trace() > (*covs)[b].common.trace()) (*covs)[b] = (*slow_covs)[b];
  }

  DriftTrack out;
  for (size_t b = 0; b < P.J; ++b) {
    const auto i = static_cast<Eigen::Index>(2 * b);
    GdDrift gdr;
    gdr.xy_m = x.segment<2>(i);
    gdr.marginal_cov_m2 = (*covs)[b].marginal;
    gdr.common_cov_m2 = (*covs)[b].common;
    if (P.R == 0) {
      // No absolute reference: the scene's translation is not observable at all (the prior's zero
      // mean is no measurement); the region carries the GPS's own level for it, as lsq's does.
      gdr.common_cov_m2 += sigma_cfg * sigma_cfg * Eigen::Matrix2d::Identity();
      gdr.marginal_cov_m2 += sigma_cfg * sigma_cfg * Eigen::Matrix2d::Identity();
    }
    for (const Obs& o : P.obs) gdr.measurements += o.gd == b ? 1 : 0;
    if (P.bias_w > 0) gdr.range_bias_m = P.bias(x, b);
    out.gds.emplace(std::string(gds[gd_of[b]].gd_id), gdr);
  }
  for (const auto& [id, d] : P.drones) {
    DroneDrift dd;
    dd.t0_ns = d.t0_ns;
    dd.spacing_s = p.knot_spacing_s;
    // The whole GPS error at each knot: the Gauss-Markov part plus the constant offset.
    for (size_t k = 0; k < d.knots; ++k) dd.knots.push_back(seg(x, d.offset + k) + seg(x, d.slow));
    out.drones.emplace(id, std::move(dd));
  }
  out.sigma_lin_m = P.sigma_xy(cov_model);
  out.measurements = P.obs.size();
  out.fixes = P.gobs.size();
  out.iterations = best_fit.iterations;
  out.rms_residual_m = std::sqrt(rss / static_cast<double>(P.obs.size()));
  out.chi2_per_measurement = chi2;
  out.model = {best.sgm, best.tau, best.sw, best.ss};
  out.log_evidence = best_fit.log_evidence;
  out.models_tried = static_cast<int>(tried.size());
  out.referenced = P.R > 0;
  out.references = std::move(checks);
  out.note = fmt_model(out.model);
  if (!out.referenced)
    out.note += "; no ground reference: the translation common to all GDs is unobservable (region widened)";
  if (debug) std::fprintf(stderr, "drift final: %s (%zu measurements)\n", out.note.c_str(), out.measurements);
  for (const ReferenceCheck& c : out.references)
    if (!c.used) out.note += "; " + c.drone_id + " " + c.phase + " dropped (" + c.why + ")";
  return out;
}

}  // namespace uavloc::localization
