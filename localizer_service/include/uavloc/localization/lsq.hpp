#pragma once
// `lsq`: least squares on all measurements of one GD (the paper's OMNI-style trilateration, but
// over every usable measurement instead of a chosen triple).
//
// - Uses the measurements with finite waypoint, slant > 0 and ground distance >= d_min
//   (params.min_ground_distance_m): below d_min the ground distance carries the h/d blow-up of the
//   paper's E_d.
// - Initial guess: the linearised circle system on ground distances, each circle equation minus
//   their mean (the same system as subtracting one equation from the others, but symmetric: its
//   matrix is twice the centred waypoint projections, so its singular values measure the spread),
//   solved with Eigen's SVD. Then Gauss-Newton with step halving on the slant residuals
//   |W_i - (x, y, z_gd)| - s_i.
// - Covariance sigma^2 (J^T J)^-1 with sigma^2 = max(RSS / (n - 2), (eps_s / 2)^2), so that three
//   exact measurements do not claim zero error; plus gamma_d's isotropic term, and the systematic
//   range errors' (a constant offset of range_bias_sigma_m, a scale of range_scale_sigma) projected
//   on the position by (J^T J)^-1 J^T (the residuals cannot show them); bound_m =
//   sqrt(5.991 * largest eigenvalue), the radius of the 95 % error ellipse's major axis.
// Not localized: fewer than 3 usable measurements ("insufficient: ..."), ground projections
// (nearly) collinear or a mirror solution that fits as well ("degenerate geometry: ..."), or
// Gauss-Newton not converging ("diverged: ...").
#include <span>

#include "uavloc/localization/algorithm.hpp"

namespace uavloc::localization {

Result lsq(std::span<const Measurement> measurements, const AlgorithmParams& params);

}  // namespace uavloc::localization
