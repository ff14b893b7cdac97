#pragma once
// The paper's six algorithms (Bettisorbelli et al.; the reading of
// docs/algorithms.md), each a pure function like lsq().
//
// Shared contract:
// - Usable measurements: finite waypoint and slant, ground distance >= d_min. Measurements are
//   taken in canonical order (stamp, drone, ...), so the result does not depend on arrival order.
// - Scans: the measurements, in stamp order per drone, are cut into straight segments (a new one
//   starts at a turn of more than ~2 m off the current line or a gap of more than 2 s): the vertical
//   scans and the horizontal legs of the mission pattern.
// - "At distance d": on a segment, the waypoints with d_i in [d - tau, d + tau]; the two crossings
//   of the circle of radius d are the first and the last of them (when none is within tau, the
//   closest within 3 tau). The chord between the crossings of the chosen scan is the one closest
//   to d * sqrt(2) (its circles then cross at right angles: the best-conditioned intersection).
// - Angles (beta, the paper's three angles the lines W'_i P divide the turn angle into, summing to
//   pi) are judged around an estimate made from the measurements (never the truth): the estimate
//   itself, or a coarse trilateration when selecting.
// - bound_m: trilateration-based (scan, omni): eps_L = eps_d / sin(beta_min / 2), eps_d the largest
//   E_d(h, d_i) of the triple. drbc: eps_d / sin(beta / 2) of its two circles. drf: (eps_d + tau) /
//   sin(beta_min / 2). ioc, ioa: (eps_d + Iw) / sin(beta / 2) of A1, A2 (their areas are Iw wide).
// - Covariance: none (NaN); measurements_used = the waypoints the construction used.
// Not localized (reason): too few usable measurements, a GD heard from one scan only, no waypoint
// at distance d on two scans, degenerate (collinear) triple, ambiguous mirror.
#include <span>

#include "uavloc/localization/algorithm.hpp"

namespace uavloc::localization {

// The paper's ground error bound E_d (Eq. Ed): gamma_d + (h / d) gamma_h + eps_s sqrt(1 + h^2/d^2)
// for a waypoint h above the GD's antenna at ground distance d (infinite for d = 0).
double ground_error_bound_m(double h_m, double d_m, const AlgorithmParams& params);

// The paper's angles: the three angles the lines P-W'_i divide the turn angle at p into (sum pi);
// returns the smallest (radians).
double min_line_angle_rad(const Eigen::Vector2d& p, const Eigen::Vector2d& w1,
                          const Eigen::Vector2d& w2, const Eigen::Vector2d& w3);

Result scan(std::span<const Measurement> measurements, const AlgorithmParams& params);
Result omni(std::span<const Measurement> measurements, const AlgorithmParams& params);
Result drbc(std::span<const Measurement> measurements, const AlgorithmParams& params);
Result drf(std::span<const Measurement> measurements, const AlgorithmParams& params);
Result ioc(std::span<const Measurement> measurements, const AlgorithmParams& params);
Result ioa(std::span<const Measurement> measurements, const AlgorithmParams& params);

}  // namespace uavloc::localization
