#pragma once
// The drone's position errors, each source switchable: GPS rolling error (x, y) and barometric
// altitude error (z), either the paper's model (first-order Gauss-Markov, stationary, scaled so
// |e_xy| <= gamma_d and |e_z| <= gamma_h 95 % of the time; correlation times 30 s and 10 s) or
// WHITE noise (independent Gaussians of the same sigmas at every sample, the model the Cramer-Rao
// bound assumes). Each source draws from its own Rng stream, seeded from the one seed, so switching
// one source off leaves the others' sequences unchanged. Not thread-safe.
//
// The mismatch suite's GPS classes (issue 12: errors the localizer's model does not assume; the
// altitude error stays the paper's Gauss-Markov and the UWB error the truncated Gaussian in all
// three). Their extra random numbers come from streams of their own (kStreamGpsWalk, ...), so the
// paper's and the white mode's draws are exactly what they were before these modes existed:
//   RANDOM_WALK: e_xy(t) = b + w(t): a constant bias b of magnitude gps_bias_m in a seeded random
//     direction (an uncorrected datum / antenna-offset error, or the slowly wandering position of a
//     receiver that never converges) plus a random walk w started at 0 at the first sample whose
//     per-axis standard deviation grows as gps_walk_m_per_sqrt_s * sqrt(t) (white velocity noise
//     integrated: no correlation time, the error never returns). Defaults from gamma_d: b =
//     gamma_d / 2 and the walk's own 95 % horizontal radius reaching gamma_d after 600 s (10 min),
//     so |e_xy| stays within 1.5 gamma_d over a 10-minute mission 95 % of the time. Non-stationary:
//     no "95 % level" holds for every t.
//   STEPS: the paper's Gauss-Markov drift (the same draws as PAPER, so STEPS minus PAPER is the
//     steps alone) plus gps_steps jumps (satellite constellation changes: the fix jumps and stays),
//     each of magnitude uniform in [0, gps_step_m] in a uniformly random direction, at instants
//     uniform in a window (Flight: from takeoff to touchdown). The jumps add to the paper's level.
//   MIXTURE: white noise plus Gauss-Markov of the paper's correlation time, independent, splitting
//     the paper's per-axis variance: gps_white_fraction of it white (multipath / receiver noise),
//     the rest correlated (the atmospheric / orbit drift), so the sum is Gaussian with the same
//     total 95 % horizontal level gamma_d. The Gauss-Markov part is PAPER's draws scaled by
//     sqrt(1 - gps_white_fraction).
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "uavloc/sim/noise.hpp"

namespace uavloc::sim {

enum class NoiseMode { kPaper, kWhite, kNone, kRandomWalk, kSteps, kMixture };

struct ErrorParams {
  NoiseMode mode = NoiseMode::kPaper;
  double eps_s_m = 0.10;
  double gamma_d_m = 0.8;
  double gamma_h_m = 0.15;
  bool uwb = true, gps = true, baro = true;
  double gps_tau_s = 30, baro_tau_s = 10;
  // kRandomWalk (unset: derived from gamma_d as above).
  std::optional<double> gps_walk_m_per_sqrt_s, gps_bias_m;
  // kSteps.
  unsigned gps_steps = 1;
  double gps_step_m = 1;
  // kMixture: share of the per-axis GPS variance that is white, in [0, 1].
  double gps_white_fraction = 0.5;
  // Effective values: 0 when the source or all noise is off.
  double eff_eps_s() const { return mode == NoiseMode::kNone || !uwb ? 0 : eps_s_m; }
  double eff_gamma_d() const { return mode == NoiseMode::kNone || !gps ? 0 : gamma_d_m; }
  double eff_gamma_h() const { return mode == NoiseMode::kNone || !baro ? 0 : gamma_h_m; }
  // kRandomWalk's diffusion (m / sqrt(s), per axis) and bias magnitude (m); 0 when the GPS is off.
  double eff_walk_m_per_sqrt_s() const;
  double eff_gps_bias_m() const;
};

// The random walk's default horizon: its 95 % horizontal radius reaches gamma_d after this long.
inline constexpr double kWalkHorizonS = 600;
// STEPS' window when nobody schedules it (PositionErrors used without a Flight).
inline constexpr double kDefaultStepWindowS = 600;

// Independent streams derived from one seed (stream ids are fixed per source; new sources get new
// ids, never an existing stream, so adding a source leaves every other sequence unchanged).
Rng make_stream(uint64_t seed, uint64_t stream);
// A sub-stream of a source, one per `sub` (e.g. per GD address).
Rng make_stream(uint64_t seed, uint64_t stream, uint64_t sub);
enum Stream : uint64_t {
  kStreamGps = 1,
  kStreamBaro = 2,
  kStreamUwb = 3,
  kStreamLink = 4,
  kStreamGpsWalk = 5,     // RANDOM_WALK: the bias direction, then the walk's increments
  kStreamGpsSteps = 6,    // STEPS: the jumps' instants, directions and sizes
  kStreamGpsWhite = 7,    // MIXTURE: the white part
  kStreamAnchorBias = 8,  // Flight: each GD's constant range offset (sub-stream per UWB address)
};

class PositionErrors {
 public:
  struct GpsStep {
    double t_s;          // on this object's clock (the sum of the dt given to step())
    Eigen::Vector2d d_m;  // the jump, kept from t_s on
  };

  PositionErrors(const ErrorParams& p, uint64_t seed);
  // Advances by dt (the time since the previous sample) and returns (e_x, e_y, e_z).
  Eigen::Vector3d step(double dt_s);
  const Eigen::Vector3d& value() const { return e_; }

  // STEPS: (re)draws the jumps' instants uniformly in [t0, t1] (the constructor uses
  // [0, kDefaultStepWindowS]); deterministic for the seed. Call before the first step().
  void schedule_steps(double t0_s, double t1_s);
  const std::vector<GpsStep>& steps() const { return steps_; }
  // RANDOM_WALK's constant bias (zero in the other modes).
  const Eigen::Vector2d& bias() const { return bias_; }

 private:
  ErrorParams p_;
  uint64_t seed_;
  Rng gps_rng_, baro_rng_;
  GaussMarkov ex_, ey_, ez_;
  Rng walk_rng_, white_rng_;
  Eigen::Vector2d bias_ = Eigen::Vector2d::Zero(), walk_ = Eigen::Vector2d::Zero();
  std::vector<GpsStep> steps_;
  size_t steps_taken_ = 0;
  Eigen::Vector2d step_sum_ = Eigen::Vector2d::Zero();
  double t_s_ = 0;
  Eigen::Vector3d e_ = Eigen::Vector3d::Zero();
};

}  // namespace uavloc::sim
