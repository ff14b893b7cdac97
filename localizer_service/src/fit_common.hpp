#pragma once
// Internal to the algorithms' sources: constants and helpers the fits share.
#include <Eigen/Dense>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "uavloc/localization/types.hpp"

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
// The positive semi-definite part of a symmetric 2x2 matrix (its negative eigenvalues set to 0;
// only the lower triangle is read): how much one covariance exceeds another along any direction.
inline Eigen::Matrix2d psd_part(const Eigen::Matrix2d& m) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(m);
  const Eigen::Vector2d lambda = eig.eigenvalues().cwiseMax(0.0);
  return eig.eigenvectors() * lambda.asDiagonal() * eig.eigenvectors().transpose();
}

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

// The linearised circle equations on the GD's plane, centred on the waypoints' mean projection c:
// |x - p_i|^2 = d_i^2 minus their mean gives 2 (p_i - c) . u = |p_i - c|^2 - mean|p - c|^2
// - (d_i^2 - mean d^2), with x = c + u. The start of lsq and robust; the spreads (RMS of the
// waypoints about c along / across their principal axis) tell collinear geometry.
struct Linearised {
  Eigen::Vector2d centre;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd;  // of 2 C; svd.matrixV().col(0) is the principal axis
  Eigen::VectorXd b;
  double spread_major_m = 0, spread_minor_m = 0;
  Eigen::Vector2d start() const { return centre + svd.solve(b); }
};

inline Linearised linearise(const std::vector<const Measurement*>& ms) {
  const auto rows = static_cast<Eigen::Index>(ms.size());
  Linearised l;
  l.centre = Eigen::Vector2d::Zero();
  for (const Measurement* m : ms) l.centre += m->waypoint_m.head<2>();
  l.centre /= static_cast<double>(ms.size());
  Eigen::MatrixXd C(rows, 2);
  Eigen::VectorXd cc(rows), dd(rows);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const Measurement& m = *ms[static_cast<size_t>(i)];
    C.row(i) = (m.waypoint_m.head<2>() - l.centre).transpose();
    cc(i) = C.row(i).squaredNorm();
    dd(i) = m.ground_m * m.ground_m;
  }
  l.b = (cc.array() - cc.mean()).matrix() - (dd.array() - dd.mean()).matrix();
  l.svd.compute(2.0 * C, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::Vector2d sv = l.svd.singularValues() / 2.0;  // singular values of C
  l.spread_major_m = sv(0) / std::sqrt(static_cast<double>(ms.size()));
  l.spread_minor_m = sv(1) / std::sqrt(static_cast<double>(ms.size()));
  return l;
}

// printf into a not-localized reason; PositionEstimate.reason is a string<127>.
template <class... A>
std::string format(const char* fmt, A... args) {
  char buf[128];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

}  // namespace uavloc::localization::detail
