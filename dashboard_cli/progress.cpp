#include "uavloc/dashboard/progress.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace uavloc::dashboard {

std::optional<sim::MissionPath> mission_path(const MissionView& m) {
  if (!has_area(m)) return std::nullopt;
  sim::PathParams p;
  p.x_min_m = m.area_x_min_m;
  p.x_max_m = m.area_x_max_m;
  p.y_min_m = m.area_y_min_m;
  p.y_max_m = m.area_y_max_m;
  p.scan_spacing_m = m.scan_spacing_m;
  p.altitude_m = std::isfinite(m.altitude_m) ? m.altitude_m : 0.0;
  p.gd_height_m = std::isfinite(m.gd_height_m) ? m.gd_height_m : 0.0;
  return sim::MissionPath(p);
}

double PathProgress::update(double x_m, double y_m, double z_m, int64_t stamp_ns) {
  if (!std::isfinite(x_m) || !std::isfinite(y_m)) return progress_m();
  const Eigen::Vector3d q(x_m, y_m, std::isfinite(z_m) ? z_m : 0.0);
  const auto& v = path_.vertices();
  double lo = 0, hi = path_.length_m();
  if (s_m_) {
    lo = *s_m_ - kMaxBehind_m;
    hi = *s_m_ + kMaxAdvance_m;
    // Also allow for the distance flown since the previous match.
    if (last_ns_ != 0 && stamp_ns > last_ns_) {
      const Eigen::Vector3d prev = path_.at(*s_m_);
      hi += (q - prev).norm();
    }
  }
  double best_s = s_m_.value_or(0.0), best_d = std::numeric_limits<double>::infinity();
  double cum = 0;
  for (size_t i = 1; i < v.size(); ++i) {
    const Eigen::Vector3d a = v[i - 1], d = v[i] - v[i - 1];
    const double len = d.norm();
    const double seg_lo = cum, seg_hi = cum + len;
    cum = seg_hi;
    if (seg_hi < lo || seg_lo > hi) continue;
    double t = len > 0 ? std::clamp((q - a).dot(d) / (len * len), 0.0, 1.0) : 0.0;
    // Stay inside the window on this segment.
    if (len > 0) t = std::clamp(t, std::max(0.0, (lo - seg_lo) / len), std::min(1.0, (hi - seg_lo) / len));
    const double dist = (a + t * d - q).norm();
    if (dist < best_d - 1e-9) {
      best_d = dist;
      best_s = seg_lo + t * len;
    }
  }
  if (!s_m_) {
    first_s_m_ = best_s;
    first_ns_ = stamp_ns;
  }
  s_m_ = best_s;
  last_ns_ = stamp_ns;
  return best_s;
}

double PathProgress::remaining_s(double nominal_speed_mps) const {
  const double left_m = std::max(0.0, path_.length_m() - progress_m());
  const double span_s = static_cast<double>(last_ns_ - first_ns_) * 1e-9;
  const double flown_m = progress_m() - first_s_m_;
  if (s_m_ && span_s >= 5.0 && flown_m >= 10.0) return left_m / (flown_m / span_s);
  if (nominal_speed_mps > 0) return left_m / nominal_speed_mps;
  return kNaN;
}

}  // namespace uavloc::dashboard
