#pragma once
// The drone's GPS drift, estimated jointly from every GD's measurements (beyond the paper).
//
// Why: the rolling error is not noise per waypoint but a slow drift (a first-order Gauss-Markov
// process, correlation time tau of tens of seconds) common to everything the drone measures at
// that time. A per-GD fit, however weighted, lands on the drift's mean over that GD's visibility.
// But the tag ranges several GDs per epoch and every GD is seen from many epochs, so the shape of
// the drone's true track is observable from the ranges; only a rigid motion of the whole scene
// is not, and the drift's prior (zero mean, sigma from gamma_d, correlation tau) fixes that.
//
// Model: per drone, the horizontal drift d(t) is linear between knots every knot_spacing_s;
// true drone position = reported waypoint - (d(t), 0). Unknowns: every localizable GD's (x, y) and
// every knot. Cost: robust loss (Huber or Cauchy as `robust`) on the whitened slant residuals
// (sigma^2 = sigma_s^2 + sigma_z^2 (dz/s)^2 + sigma_lin^2 (d/s)^2, sigma_lin the drift's
// deviation from a straight line within a knot interval), plus the exact Gauss-Markov prior of the
// knots (d_0 ~ N(0, sigma^2), d_k+1 - phi d_k ~ N(0, sigma^2 (1 - phi^2)), phi = exp(-spacing /
// tau)). Gauss-Newton with step halving on the sparse normal equations (Eigen SimplicialLDLT),
// started from each GD's `robust` fit without the correction and zero drift.
// Known true positions of the drone (DriftFix, e.g. on HOME before takeoff) observe the drift
// directly and pin that common translation.
//
// Each GD's result carries the marginal covariance of its position under the model (the joint
// inverse Hessian's 2x2 block) and the part of it the per-GD fit cannot see (marginal minus
// conditional): the common uncertainty of the drift after the correction.
// Deterministic: GDs in the order given, measurements in canonical order (the caller sorts).
#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "uavloc/localization/algorithm.hpp"

namespace uavloc::localization {

struct DriftParams {
  double correlation_s = 30;   // tau of the rolling error; <= 0: white, no drift estimated
  double knot_spacing_s = 2;
  int max_iterations = 30;
  size_t min_gds = 2;          // localizable GDs needed (one GD alone cannot tell drift from position)
};

// One drone's estimated drift: d(t0 + k * spacing) = knots[k], linear in between, held at the ends.
struct DroneDrift {
  int64_t t0_ns = 0;
  double spacing_s = 1;
  std::vector<Eigen::Vector2d> knots;
  Eigen::Vector2d at(int64_t t_ns) const;
};

struct GdDrift {
  Eigen::Vector2d xy_m = Eigen::Vector2d::Zero();  // the joint fit's position
  Eigen::Matrix2d marginal_cov_m2 = Eigen::Matrix2d::Zero();
  Eigen::Matrix2d common_cov_m2 = Eigen::Matrix2d::Zero();  // marginal - conditional (PSD-clamped)
  size_t measurements = 0;
};

struct DriftTrack {
  std::map<std::string, DroneDrift, std::less<>> drones;
  std::map<std::string, GdDrift, std::less<>> gds;
  double sigma_lin_m = 0;  // per-axis drift left within a knot interval (robust weights with it)
  size_t measurements = 0;
  size_t fixes = 0;
  int iterations = 0;
  double rms_residual_m = 0;

  // The measurement with its waypoint corrected for the drone's drift (unchanged for a drone
  // without a track) and its ground distance recomputed.
  Measurement corrected(const Measurement& m, double gd_height_m) const;
};

// A direct observation of a drone's drift: at stamp_ns the drone's true horizontal position was
// known (e.g. standing on HOME before takeoff), so its reported position minus that is the drift.
struct DriftFix {
  std::string drone_id;
  int64_t stamp_ns = 0;
  Eigen::Vector2d drift_m = Eigen::Vector2d::Zero();
  double sigma_m = 0.05;  // per axis
};

struct GdMeasurementsRef {
  std::string_view gd_id;
  std::span<const Measurement> measurements;  // canonical order
  AlgorithmParams params;                     // with this GD's height
};

// nullopt when the drift is off (correlation_s <= 0), fewer than min_gds GDs are localizable by
// `robust` or the joint fit fails. `fixes` of drones with measurements add their observation (the
// drone's knots then start at the earliest fix): without any, the translation common to all GDs
// and the drift rests on the prior alone.
std::optional<DriftTrack> estimate_drift(std::span<const GdMeasurementsRef> gds, const DriftParams& p,
                                         std::span<const DriftFix> fixes = {});

}  // namespace uavloc::localization
