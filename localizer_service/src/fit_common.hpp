#pragma once
// Internal to the algorithms' sources: constants and helpers the fits share.
#include <cmath>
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

// The robust loss rho(u) on a whitened residual u (Huber, or Cauchy, of scale k in sigmas; see
// AlgorithmParams) and its IRLS weight rho'(u) / u. Shared by robust and the joint drift fit.
inline double robust_loss(double u, bool huber, double k) {
  const double a = std::abs(u);
  if (huber) return a <= k ? 0.5 * u * u : k * a - 0.5 * k * k;
  return 0.5 * k * k * std::log1p((u / k) * (u / k));
}
inline double robust_weight(double u, bool huber, double k) {
  const double a = std::abs(u);
  if (huber) return a <= k ? 1.0 : k / a;
  return 1.0 / (1.0 + (u / k) * (u / k));
}

// printf into a not-localized reason; PositionEstimate.reason is a string<127>.
template <class... A>
std::string format(const char* fmt, A... args) {
  char buf[128];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

}  // namespace uavloc::localization::detail
