#include "uavloc/sim/error_sources.hpp"

#include <algorithm>
#include <cmath>

namespace uavloc::sim {
namespace {

// MIXTURE splits the paper's per-axis variance; every other mode keeps the paper's sigma (PAPER's
// expression unchanged, so its numbers are bit for bit the same).
double gm_sigma(const ErrorParams& p) {
  const double s = sigma_2d_95(p.eff_gamma_d());
  return p.mode == NoiseMode::kMixture ? s * std::sqrt(1 - std::clamp(p.gps_white_fraction, 0.0, 1.0)) : s;
}

double normal(double sigma, Rng& rng) { return sigma > 0 ? std::normal_distribution<double>(0, sigma)(rng) : 0.0; }

}  // namespace

double ErrorParams::eff_walk_m_per_sqrt_s() const {
  if (eff_gamma_d() <= 0) return 0;
  // Per axis sigma(t) = q sqrt(t); 95 % horizontal radius = sigma_2d_95^-1: gamma_d at the horizon.
  return gps_walk_m_per_sqrt_s ? *gps_walk_m_per_sqrt_s : sigma_2d_95(gamma_d_m) / std::sqrt(kWalkHorizonS);
}

double ErrorParams::eff_gps_bias_m() const {
  if (eff_gamma_d() <= 0) return 0;
  return gps_bias_m ? *gps_bias_m : gamma_d_m / 2;
}

Rng make_stream(uint64_t seed, uint64_t stream) {
  std::seed_seq s{static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32), static_cast<uint32_t>(stream)};
  return Rng(s);
}

Rng make_stream(uint64_t seed, uint64_t stream, uint64_t sub) {
  std::seed_seq s{static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32), static_cast<uint32_t>(stream),
                  static_cast<uint32_t>(sub), static_cast<uint32_t>(sub >> 32)};
  return Rng(s);
}

PositionErrors::PositionErrors(const ErrorParams& p, uint64_t seed)
    : p_(p),
      seed_(seed),
      gps_rng_(make_stream(seed, kStreamGps)),
      baro_rng_(make_stream(seed, kStreamBaro)),
      ex_(gm_sigma(p), p.gps_tau_s, gps_rng_),
      ey_(gm_sigma(p), p.gps_tau_s, gps_rng_),
      ez_(sigma_1d_95(p.eff_gamma_h()), p.baro_tau_s, baro_rng_),
      walk_rng_(make_stream(seed, kStreamGpsWalk)),
      white_rng_(make_stream(seed, kStreamGpsWhite)) {
  if (p_.mode == NoiseMode::kPaper) e_ = Eigen::Vector3d(ex_.value(), ey_.value(), ez_.value());
  if (p_.mode == NoiseMode::kRandomWalk) {
    const double a = std::uniform_real_distribution<double>(0, 2 * M_PI)(walk_rng_);
    bias_ = p_.eff_gps_bias_m() * Eigen::Vector2d(std::cos(a), std::sin(a));
    e_ = Eigen::Vector3d(bias_.x(), bias_.y(), ez_.value());
  }
  if (p_.mode == NoiseMode::kSteps || p_.mode == NoiseMode::kMixture) {
    e_ = Eigen::Vector3d(ex_.value(), ey_.value(), ez_.value());
  }
  schedule_steps(0, kDefaultStepWindowS);
}

void PositionErrors::schedule_steps(double t0_s, double t1_s) {
  steps_.clear();
  steps_taken_ = 0;
  step_sum_.setZero();
  if (p_.mode != NoiseMode::kSteps || p_.eff_gamma_d() <= 0) return;
  Rng rng = make_stream(seed_, kStreamGpsSteps);
  std::uniform_real_distribution<double> u(0, 1);
  for (unsigned i = 0; i < p_.gps_steps; ++i) {
    // Fixed order per step: instant, direction, size.
    const double t = t0_s + u(rng) * std::max(0.0, t1_s - t0_s);
    const double a = 2 * M_PI * u(rng);
    const double m = p_.gps_step_m * u(rng);
    steps_.push_back({t, m * Eigen::Vector2d(std::cos(a), std::sin(a))});
  }
  std::stable_sort(steps_.begin(), steps_.end(), [](const GpsStep& a, const GpsStep& b) { return a.t_s < b.t_s; });
}

Eigen::Vector3d PositionErrors::step(double dt_s) {
  t_s_ += dt_s;
  if (p_.mode == NoiseMode::kWhite) {
    const double sd = sigma_2d_95(p_.eff_gamma_d()), sh = sigma_1d_95(p_.eff_gamma_h());
    auto n = [](double s, Rng& r) { return s > 0 ? std::normal_distribution<double>(0, s)(r) : 0.0; };
    const double x = n(sd, gps_rng_), y = n(sd, gps_rng_);
    e_ = Eigen::Vector3d(x, y, n(sh, baro_rng_));
  } else if (p_.mode == NoiseMode::kPaper) {
    const double x = ex_.step(dt_s, gps_rng_), y = ey_.step(dt_s, gps_rng_);
    e_ = Eigen::Vector3d(x, y, ez_.step(dt_s, baro_rng_));
  } else if (p_.mode == NoiseMode::kNone) {
    e_.setZero();
  } else {
    Eigen::Vector2d xy;
    if (p_.mode == NoiseMode::kRandomWalk) {
      const double q = p_.eff_walk_m_per_sqrt_s();
      if (dt_s > 0 && q > 0) {
        const double sx = normal(q * std::sqrt(dt_s), walk_rng_), sy = normal(q * std::sqrt(dt_s), walk_rng_);
        walk_ += Eigen::Vector2d(sx, sy);
      }
      xy = bias_ + walk_;
    } else if (p_.mode == NoiseMode::kSteps) {
      const double x = ex_.step(dt_s, gps_rng_), y = ey_.step(dt_s, gps_rng_);
      while (steps_taken_ < steps_.size() && steps_[steps_taken_].t_s <= t_s_) step_sum_ += steps_[steps_taken_++].d_m;
      xy = Eigen::Vector2d(x, y) + step_sum_;
    } else {  // kMixture
      const double x = ex_.step(dt_s, gps_rng_), y = ey_.step(dt_s, gps_rng_);
      const double sw = sigma_2d_95(p_.eff_gamma_d()) * std::sqrt(std::clamp(p_.gps_white_fraction, 0.0, 1.0));
      const double wx = normal(sw, white_rng_), wy = normal(sw, white_rng_);
      xy = Eigen::Vector2d(x + wx, y + wy);
    }
    e_ = Eigen::Vector3d(xy.x(), xy.y(), ez_.step(dt_s, baro_rng_));
  }
  return e_;
}

}  // namespace uavloc::sim
