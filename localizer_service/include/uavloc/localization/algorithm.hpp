#pragma once
// Localization algorithms: pure functions (measurements of one GD, params) -> estimate, or "not
// localized, because ...". They keep no state, read no clock and are safe to call from any thread.
// Each one is registered by name in algorithms() so the service selects them with --algorithms.
#include <Eigen/Core>

#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <variant>

#include "uavloc/localization/error_model.hpp"
#include "uavloc/localization/types.hpp"

namespace uavloc::localization {

// Inputs shared by the algorithms; each uses the fields it needs.
struct AlgorithmParams {
  double gd_height_m = 1;              // z of the GD's antenna (known, from the station config)
  double min_ground_distance_m = 5;    // d_min: measurements with ground distance below are dropped
  double eps_s_m = 0.10;               // instrumental (UWB) accuracy: floors the fitted sigma
  // Rolling (GPS) accuracy, 95 %: the drone's reported position drifts slowly (tens of seconds),
  // so its error is an offset common to many waypoints that no fit can average away or see in
  // its residuals. Covariances add it as an isotropic term of its per-axis sigma.
  double gamma_d_m = 0;
  // Degenerate geometry: the waypoints' ground projections are (nearly) collinear when their RMS
  // spread across their principal axis is below min_spread_m, or below min_spread_ratio times the
  // spread along it. A GD heard from one vertical scan is then mirror-ambiguous.
  double min_spread_m = 1.0;
  double min_spread_ratio = 1e-3;
  double gamma_h_m = 0;                // altitude (barometric) accuracy, 95 %: the E_d model
  // The A2G link (error_model.hpp): P(LoS) by elevation in this environment; NLoS ranges are
  // longer by an exponential bias of mean nlos_bias_m and exist up to nlos_range_m. robust expects
  // it (mean off the slant, variance into the weight); OPEN (the default here): no NLoS.
  Environment environment = Environment::kOpen;
  double nlos_bias_m = 0.3;
  double nlos_range_m = 35;
  // The paper's selection parameters (scan, drbc, drf, ioc, ioa): target ground distance d,
  // tolerance tau (selected waypoints have d_i in [d - tau, d + tau]; when a scan has none within
  // tau, its closest one within 3 tau is taken), minimum angle beta (0 = unconstrained) judged
  // around a coarse estimate made from the measurements.
  double target_ground_m = 20;
  double ground_tolerance_m = 1;
  double min_angle_deg = 0;
  // robust: loss on the whitened residual r_i / sigma_i; Huber (true) or Cauchy (false) with
  // this scale (in sigmas). Huber 1.345 keeps 95 % efficiency on Gaussian noise.
  bool robust_huber = true;
  double robust_loss_scale = 1.345;
  // robust: also drop measurements with ground distance below this times the drone's height above
  // the GD (0: off). Near overhead a slant carries the (correlated, unmodelled-as-such) altitude
  // drift into the ground plane amplified by h/d; the service sets 1 (elevation <= 45 degrees).
  double robust_min_d_over_h = 0;
  // robust, set by the localizer when the drone's drift was estimated jointly (drift.hpp) and the
  // waypoints corrected for it: robust then weights with drift_sigma_xy_m (the per-axis drift
  // left per measurement after the correction) instead of gamma_d's sigma, adds drift_cov_m2 (the
  // correction's common uncertainty for this GD) to its covariance instead of gamma_d's isotropic
  // term, and reports drift_crb_m (the joint model's bound for this GD) as crb_m.
  bool drift_corrected = false;
  double drift_sigma_xy_m = 0;
  Eigen::Matrix2d drift_cov_m2 = Eigen::Matrix2d::Zero();
  double drift_crb_m = std::numeric_limits<double>::quiet_NaN();
  // robust: each GD's module has a constant range offset (the DWM1001's antenna-delay calibration
  // error, a few centimetres): estimated per GD with this prior (1 sigma; 0: not modelled). Where
  // the geometry cannot tell it from the position, its prior's uncertainty widens the region.
  double range_bias_sigma_m = 0;
  // robust and lsq: a range scale error common to every range (measured = (1 + k) true: the tag's
  // clock, a propagation speed off) of this sigma (e.g. 0.005 = 0.5 %; 0: none) is carried in the
  // region along the direction it moves the estimate. Not estimated: a fit of k absorbs other
  // range-dependent errors (altitude, NLoS) and moves every estimate with them.
  double range_scale_sigma = 0;
  // lsq, set by the localizer when the joint drift fit ran: the second moment of the drone's GPS
  // error over this GD's measurements as that fit estimated it (its track, plus its uncertainty
  // for this GD). lsq's estimate does not use it; its region's GPS term is the larger of this and
  // gamma_d's isotropic one, so a GPS worse than the table (a step, a slow drift) widens it.
  Eigen::Matrix2d gps_error_m2 = Eigen::Matrix2d::Zero();
  int max_iterations = 50;             // Gauss-Newton
  double tolerance_m = 1e-9;           // Gauss-Newton stops when a step is shorter than this
};

struct Estimate {
  Eigen::Vector2d xy_m = Eigen::Vector2d::Zero();
  Eigen::Matrix2d cov_m2 = Eigen::Matrix2d::Constant(std::numeric_limits<double>::quiet_NaN());
  double bound_m = std::numeric_limits<double>::quiet_NaN();  // algorithm-specific error bound
  size_t measurements_used = 0;
  double rms_residual_m = std::numeric_limits<double>::quiet_NaN();
  // robust only: the Cramer-Rao bound of the geometry, sqrt(trace(FIM^-1)) (m, RMSE lower bound of
  // any unbiased estimator under the error model's independent per-measurement sigmas).
  double crb_m = std::numeric_limits<double>::quiet_NaN();
  // What the estimate rests on when that is not the algorithm's plain model (robust: the GPS model
  // learnt, references dropped, a fallback and why); empty otherwise.
  std::string note;
  // robust with range_bias_sigma_m > 0: the GD module's range offset estimated (m), else NaN.
  double range_bias_m = std::numeric_limits<double>::quiet_NaN();
};

struct NotLocalized {
  std::string reason;            // human readable, starts with the cause, fits 127 characters
  size_t measurements_usable = 0;
};

using Result = std::variant<Estimate, NotLocalized>;

inline bool localized(const Result& r) { return std::holds_alternative<Estimate>(r); }

using AlgorithmFn = Result (*)(std::span<const Measurement> measurements,
                               const AlgorithmParams& params);

struct AlgorithmInfo {
  std::string_view name;     // as given to --algorithm and published in PositionEstimate.algorithm
  std::string_view summary;  // one line for --help
  AlgorithmFn fn;
};

// Every registered algorithm, in a stable order.
std::span<const AlgorithmInfo> algorithms();

// nullptr when no algorithm has that name.
const AlgorithmInfo* find_algorithm(std::string_view name);

}  // namespace uavloc::localization
