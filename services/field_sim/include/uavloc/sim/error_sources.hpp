#pragma once
// The drone's position errors, each source switchable: GPS rolling error (x, y) and barometric
// altitude error (z), either the paper's model (first-order Gauss-Markov, stationary, scaled so
// |e_xy| <= gamma_d and |e_z| <= gamma_h 95 % of the time; correlation times 30 s and 10 s) or
// WHITE noise (independent Gaussians of the same sigmas at every sample, the model the Cramer-Rao
// bound assumes). Each source draws from its own Rng stream, seeded from the one seed, so switching
// one source off leaves the others' sequences unchanged. Not thread-safe.
#include <Eigen/Core>

#include "uavloc/sim/noise.hpp"

namespace uavloc::sim {

enum class NoiseMode { kPaper, kWhite, kNone };

struct ErrorParams {
  NoiseMode mode = NoiseMode::kPaper;
  double eps_s_m = 0.10;
  double gamma_d_m = 0.8;
  double gamma_h_m = 0.15;
  bool uwb = true, gps = true, baro = true;
  double gps_tau_s = 30, baro_tau_s = 10;
  // Effective values: 0 when the source or all noise is off.
  double eff_eps_s() const { return mode == NoiseMode::kNone || !uwb ? 0 : eps_s_m; }
  double eff_gamma_d() const { return mode == NoiseMode::kNone || !gps ? 0 : gamma_d_m; }
  double eff_gamma_h() const { return mode == NoiseMode::kNone || !baro ? 0 : gamma_h_m; }
};

// Independent streams derived from one seed (stream ids are fixed per source).
Rng make_stream(uint64_t seed, uint64_t stream);
enum Stream : uint64_t { kStreamGps = 1, kStreamBaro = 2, kStreamUwb = 3, kStreamLink = 4 };

class PositionErrors {
 public:
  PositionErrors(const ErrorParams& p, uint64_t seed);
  // Advances by dt (the time since the previous sample) and returns (e_x, e_y, e_z).
  Eigen::Vector3d step(double dt_s);
  const Eigen::Vector3d& value() const { return e_; }

 private:
  ErrorParams p_;
  Rng gps_rng_, baro_rng_;
  GaussMarkov ex_, ey_, ez_;
  Eigen::Vector3d e_ = Eigen::Vector3d::Zero();
};

}  // namespace uavloc::sim
