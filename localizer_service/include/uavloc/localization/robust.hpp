#pragma once
// `robust` (beyond the paper): every usable measurement (ground distance >= d_min, and >=
// robust_min_d_over_h times the height above the GD: 1 in the service, 0 = off by default), weighted
// nonlinear least squares on the slant ranges with the GD height known.
//
// - Weights 1 / sigma_i^2 from the error model: sigma_i^2 = sigma_s^2 + sigma_xy^2 (d_i / s_i)^2 +
//   sigma_z^2 (dz_i / s_i)^2 (the slant's own noise plus the drone's horizontal and vertical
//   position noise projected on the line of sight), sigma_s = eps_s / 2, sigma_xy = the per-axis
//   sigma of gamma_d (95 %, 2-D), sigma_z = gamma_h / 1.96; plus the variance of the NLoS bias
//   the error model expects at that elevation (range_error()), whose mean is taken off the slant.
// - Robust loss on the whitened residuals r_i / sigma_i (Huber, or Cauchy), iteratively
//   reweighted Gauss-Newton with step halving: an NLoS range (always too long) loses its weight.
// - Initial guess: the linearised circle system (as lsq); the mirror image across the waypoints'
//   principal axis is refitted too and the better kept, not localized when both fit alike.
// - Covariance (J^T W J)^-1 (W the final weights / sigma_i^2), scaled by the fitted chi-square per
//   degree of freedom when that exceeds 1, plus the rolling error's isotropic term (the GPS drift is
//   common to many waypoints: no fit averages it away); bound_m = the 95 % radius of that
//   covariance's major axis, sqrt(5.991 lambda_max).
// - The module's range bias (range_bias_sigma_m > 0): slant_i = |W_i - p| + b + noise, b a third
//   unknown with that Gaussian prior; the covariance is the position's marginal over b. A range
//   scale (range_scale_sigma > 0) is not estimated; the covariance carries it along the direction
//   it moves the fit (H^-1 sum w_i j_i s_i times its sigma).
// - crb_m: the Cramer-Rao bound of the geometry, the position's block of F^-1, F = sum g_i g_i^T /
//   sigma_i^2 (+ the bias's prior), g_i = ((p - W_i)_xy / |p - W_i|, 1) at the estimate
//   (independent Gaussian errors of sigma_i).
// - With params.drift_corrected (the localizer estimated the drone's drift jointly from every GD,
//   drift.hpp, and corrected the waypoints), the rolling terms above are the correction's: the
//   per-measurement drift left (drift_sigma_xy_m) and the common uncertainty (drift_cov_m2); crb_m is
//   the joint model's bound (drift_crb_m).
#include <span>

#include "uavloc/localization/algorithm.hpp"

namespace uavloc::localization {

Result robust(std::span<const Measurement> measurements, const AlgorithmParams& params);

// Whether robust uses the measurement: finite, ground distance >= d_min and >= robust_min_d_over_h
// times the height above the GD.
bool robust_usable(const Measurement& m, const AlgorithmParams& params);

// The per-axis sigma of the rolling error, gamma_d being its 95 % 2-D radius.
double rolling_sigma_m(const AlgorithmParams& params);

// What the error model expects of one range's NLoS part (error_model.hpp): with elevation a
// (from the waypoint's height above the GD and the ground distance), P(NLoS) = 1 - P(LoS; a,
// environment), tapered by exp(-(s - nlos_range) / mu) beyond the NLoS range; an NLoS range is
// longer by an exponential bias of mean mu = nlos_bias_m. Zero in the OPEN environment.
struct RangeError {
  double nlos_probability = 0;
  double bias_m = 0;       // expected: P mu
  double variance_m2 = 0;  // of the mixture: P mu^2 (2 - P)
};
RangeError range_error(const Measurement& m, const AlgorithmParams& params);

// sigma_i of one measurement under the error model (see above; drift_sigma_xy_m in place of the
// rolling sigma when params.drift_corrected).
double measurement_sigma_m(const Measurement& m, const AlgorithmParams& params);

// The Cramer-Rao bound (m) of `measurements` for a GD at (xy, params.gd_height_m), with the
// module's range bias an unknown of prior range_bias_sigma_m when that is > 0 (what robust
// estimates); NaN when the position's Fisher information is singular.
double cramer_rao_bound_m(std::span<const Measurement> measurements, const Eigen::Vector2d& xy_m,
                          const AlgorithmParams& params);

}  // namespace uavloc::localization
