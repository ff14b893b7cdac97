#pragma once
// Internal to the algorithms' sources: constants and helpers the fits share.
#include <cstdio>
#include <string>

namespace uavloc::localization::detail {

// Chi-square quantile, 2 degrees of freedom, 95 %: P(|e|_Sigma^2 <= 5.991) = 0.95.
inline constexpr double kChi2_2dof_95 = 5.991;
// Chi-square quantile, 1 degree of freedom, 99.7 % (3 sigma).
inline constexpr double kChi2_1dof_997 = 9.0;
// Two Gauss-Newton minima closer than this are the same position; a GD this close to the line of
// its waypoints has a harmless mirror.
inline constexpr double kDistinctMinimum_m = 0.5;

// printf into a not-localized reason; PositionEstimate.reason is a string<127>.
template <class... A>
std::string format(const char* fmt, A... args) {
  char buf[128];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

}  // namespace uavloc::localization::detail
