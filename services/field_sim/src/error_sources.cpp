#include "uavloc/sim/error_sources.hpp"

namespace uavloc::sim {

Rng make_stream(uint64_t seed, uint64_t stream) {
  std::seed_seq s{static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32), static_cast<uint32_t>(stream)};
  return Rng(s);
}

PositionErrors::PositionErrors(const ErrorParams& p, uint64_t seed)
    : p_(p),
      gps_rng_(make_stream(seed, kStreamGps)),
      baro_rng_(make_stream(seed, kStreamBaro)),
      ex_(sigma_2d_95(p.eff_gamma_d()), p.gps_tau_s, gps_rng_),
      ey_(sigma_2d_95(p.eff_gamma_d()), p.gps_tau_s, gps_rng_),
      ez_(sigma_1d_95(p.eff_gamma_h()), p.baro_tau_s, baro_rng_) {
  if (p_.mode == NoiseMode::kPaper) e_ = Eigen::Vector3d(ex_.value(), ey_.value(), ez_.value());
}

Eigen::Vector3d PositionErrors::step(double dt_s) {
  if (p_.mode == NoiseMode::kWhite) {
    const double sd = sigma_2d_95(p_.eff_gamma_d()), sh = sigma_1d_95(p_.eff_gamma_h());
    auto n = [](double s, Rng& r) { return s > 0 ? std::normal_distribution<double>(0, s)(r) : 0.0; };
    const double x = n(sd, gps_rng_), y = n(sd, gps_rng_);
    e_ = Eigen::Vector3d(x, y, n(sh, baro_rng_));
  } else if (p_.mode == NoiseMode::kPaper) {
    const double x = ex_.step(dt_s, gps_rng_), y = ey_.step(dt_s, gps_rng_);
    e_ = Eigen::Vector3d(x, y, ez_.step(dt_s, baro_rng_));
  } else {
    e_.setZero();
  }
  return e_;
}

}  // namespace uavloc::sim
