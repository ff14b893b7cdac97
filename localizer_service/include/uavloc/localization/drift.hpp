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
// Model: per drone, the horizontal GPS error is c + d(t): c a constant offset (a bias, the slow
// part of a walk or of a drift of tau of minutes, prior sigma = the configured GPS level), d(t)
// linear between knots every knot_spacing_s; true drone position = reported waypoint - (c + d(t), 0).
// Unknowns: every localizable GD's (x, y), every drone's c and every knot. Cost: robust loss (Huber or Cauchy as `robust`) on the whitened slant residuals
// (sigma^2 = sigma_s^2 + sigma_z^2 (dz/s)^2 + sigma_lin^2 (d/s)^2, sigma_lin the drift's
// deviation from a straight line within a knot interval), plus the exact Gauss-Markov prior of the
// knots (d_0 ~ N(0, sigma^2), d_k+1 - phi d_k ~ N(0, sigma^2 (1 - phi^2)), phi = exp(-spacing /
// tau)). Gauss-Newton with step halving on the sparse normal equations (Eigen SimplicialLDLT),
// started from each GD's `robust` fit without the correction and zero drift.
// Ground references (GroundReference: the drone standing on its surveyed take-off point before
// takeoff and after landing) observe the drift directly and pin that common translation: every
// reported ground pose is an observation d(t) + c + w of the drift, with c the reference's placement
// error (a per-reference unknown of prior survey_sigma_m) and w the GPS's white part. A reference
// the GPS model cannot explain (a mean offset beyond its 99.9 % region) is a launch or landing
// elsewhere: dropped, and said so (ReferenceCheck).
//
// The GPS error model is learnt, not assumed: d is Gauss-Markov of sigma_gm and tau, plus white
// noise of sigma_w per pose; (sigma_gm, tau, sigma_w) maximise the Laplace approximation of the
// marginal likelihood (the evidence) over a grid around the configured values, by coordinate
// search. A white GPS then learns sigma_gm ~ 0 (no drift to correct, lsq-like weighting), a slowly
// drifting one a long tau. Where a ground reference observes the constant offset c, its prior
// level (0.1, 0.3 or 1 x the configured) is learnt too: a Gauss-Markov GPS's references are the
// drift of those moments, and a prior of the full level let c take half of them, moving every GD
// (a 16-GD field: robust 0.23 m against lsq's 0.13); the covariance keeps the configured level. Without any reference the common translation rests on the prior, whose
// level the ranges cannot observe: the covariance then uses max(learnt, configured) sigma_gm.
//
// Each GD's module may have a constant range offset (AlgorithmParams::range_bias_sigma_m > 0): one
// unknown per GD with that Gaussian prior, so the drift does not absorb it.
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

// The drone's horizontal GPS error, per axis: Gauss-Markov drift plus white noise.
struct GpsModel {
  double drift_sigma_m = 0;  // stationary sigma of the Gauss-Markov part
  double correlation_s = 30;  // its correlation time tau
  double white_sigma_m = 0;  // independent per pose
  double slow_sigma_m = 0;   // prior sigma of the drone's constant offset (learnt with a reference)
};

struct DriftParams {
  double correlation_s = 30;   // the configured tau; <= 0: white, no drift estimated
  double knot_spacing_s = 2;
  int max_iterations = 30;
  size_t min_gds = 2;          // localizable GDs needed (one GD alone cannot tell drift from position)
  bool learn = true;           // learn the GPS model (evidence search); false: the configured one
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
  // marginal - conditional (PSD-clamped), plus what a range scale of range_scale_sigma would move
  // the joint solution by (not estimated, carried)
  Eigen::Matrix2d common_cov_m2 = Eigen::Matrix2d::Zero();
  size_t measurements = 0;
  double range_bias_m = 0;  // the GD module's range offset (0 when not modelled)
};

// The drone standing on its surveyed take-off point (before takeoff or after landing): each sample
// is its reported horizontal position less that point, i.e. the GPS error then.
struct GroundReference {
  std::string drone_id;
  std::string phase;  // "before takeoff", "after landing"
  std::vector<std::pair<int64_t, Eigen::Vector2d>> samples;  // (stamp, reported - takeoff point)
  double survey_sigma_m = 0.05;  // per axis: how well the drone stood on the point
};

// What became of one reference.
struct ReferenceCheck {
  std::string drone_id, phase;
  size_t samples = 0;
  Eigen::Vector2d mean_m = Eigen::Vector2d::Zero();
  double chi2 = 0;  // of its mean under the configured GPS model (2 dof)
  bool used = false;
  std::string why;  // when not used
};

struct DriftTrack {
  std::map<std::string, DroneDrift, std::less<>> drones;
  std::map<std::string, GdDrift, std::less<>> gds;
  double sigma_lin_m = 0;  // per-axis waypoint error left per measurement (robust weights with it)
  size_t measurements = 0;
  size_t fixes = 0;        // ground reference samples used
  int iterations = 0;
  double rms_residual_m = 0;
  double chi2_per_measurement = 0;  // whitened slant residuals, robust-weighted
  GpsModel model;          // learnt (or configured when learning is off)
  double log_evidence = 0;
  int models_tried = 0;
  bool referenced = false;  // some ground reference pinned the common translation
  std::vector<ReferenceCheck> references;
  std::string note;  // one line: the model and the references, for logs and estimates

  // The measurement with its waypoint corrected for the drone's drift (unchanged for a drone
  // without a track) and its ground distance recomputed.
  Measurement corrected(const Measurement& m, double gd_height_m) const;
};

struct GdMeasurementsRef {
  std::string_view gd_id;
  std::span<const Measurement> measurements;  // canonical order
  AlgorithmParams params;                     // with this GD's height
};

// nullopt (and *why_not says why) when the drift is off (correlation_s <= 0), fewer than min_gds
// GDs are localizable by `robust`, or the joint fit fails its checks (does not converge, residuals
// the model cannot explain). References of drones without measurements are ignored. `start`: a
// GPS model to start the search from (the previous one), else the configured.
std::optional<DriftTrack> estimate_drift(std::span<const GdMeasurementsRef> gds, const DriftParams& p,
                                         std::span<const GroundReference> references = {},
                                         std::string* why_not = nullptr, const GpsModel* start = nullptr);

// The 99.9 % chi-square (2 dof) beyond which a reference is not GPS error.
inline constexpr double kReferenceChi2 = 13.816;

}  // namespace uavloc::localization
