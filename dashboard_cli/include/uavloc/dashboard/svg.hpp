#pragma once
// The map picture (SVG 1.1, plain elements only — rect, line, polyline, circle, ellipse, path,
// text, g — so browsers and rsvg-convert render it the same): the mission area, the drone's track,
// the true GD positions (labelled), every algorithm's estimates with a line from the truth to the
// estimate, the 95 % ellipse of the "robust" estimates from their covariance, a legend (per
// algorithm: localized count and mean error) and a scale bar. North is up, x east. Text is ASCII
// (other bytes become '?') and XML-escaped, so the document always parses.
#include <string>

#include "uavloc/dashboard/snapshot.hpp"

namespace uavloc::dashboard {

inline constexpr const char* kEllipseAlgorithm = "robust";
// Chi-square quantile, 2 degrees of freedom, 95 %: the ellipse is x^T C^-1 x = kChi2_95_2dof.
inline constexpr double kChi2_95_2dof = 5.991464547107979;

struct Ellipse {
  double rx_m, ry_m;  // semi-axes
  double angle_deg;   // of the rx axis, counter-clockwise from east
};
// The 95 % ellipse of a 2x2 covariance; false when it is not finite or not positive semi-definite.
bool ellipse_95(double cov_xx_m2, double cov_xy_m2, double cov_yy_m2, Ellipse& out);

// The picture of a finalized snapshot.
std::string render_svg(const Snapshot& s, const std::string& primary);

}  // namespace uavloc::dashboard
