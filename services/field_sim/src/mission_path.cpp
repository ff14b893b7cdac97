#include "uavloc/sim/mission_path.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace uavloc::sim {

MissionPath::MissionPath(const PathParams& p) {
  if (!(p.scan_spacing_m > 0) || !(p.x_max_m > p.x_min_m) || !(p.y_max_m > p.y_min_m)) {
    throw std::invalid_argument("mission path: need scan spacing > 0 and a non-empty area");
  }
  const double z = p.gd_height_m + p.altitude_m;
  const Eigen::Vector3d home_ground(p.home_xy.x(), p.home_xy.y(), 0);
  const Eigen::Vector3d home_air(p.home_xy.x(), p.home_xy.y(), z);
  // Scans at x_min, x_min + spacing, ...; the last one exactly at x_max so the area is covered.
  const int n = static_cast<int>(std::ceil((p.x_max_m - p.x_min_m) / p.scan_spacing_m - 1e-9)) + 1;
  for (int i = 0; i < n; ++i) scan_xs_.push_back(std::min(p.x_min_m + i * p.scan_spacing_m, p.x_max_m));

  vertices_ = {home_ground, home_air};
  bool up = true;  // first scan flies south -> north
  for (double x : scan_xs_) {
    const double y0 = up ? p.y_min_m : p.y_max_m, y1 = up ? p.y_max_m : p.y_min_m;
    vertices_.emplace_back(x, y0, z);
    vertices_.emplace_back(x, y1, z);
    up = !up;
  }
  vertices_.push_back(home_air);
  vertices_.push_back(home_ground);

  cumulative_.push_back(0);
  for (size_t i = 1; i < vertices_.size(); ++i) {
    cumulative_.push_back(cumulative_.back() + (vertices_[i] - vertices_[i - 1]).norm());
  }
}

Eigen::Vector3d MissionPath::at(double s_m) const {
  if (s_m <= 0) return vertices_.front();
  if (s_m >= length_m()) return vertices_.back();
  const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), s_m);
  const size_t i = static_cast<size_t>(it - cumulative_.begin());  // vertex after s
  const double seg = cumulative_[i] - cumulative_[i - 1];
  const double t = seg > 0 ? (s_m - cumulative_[i - 1]) / seg : 0;
  return vertices_[i - 1] + t * (vertices_[i] - vertices_[i - 1]);
}

bool MissionPath::vertical_at(double s_m) const {
  const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), std::clamp(s_m, 0.0, length_m()));
  const size_t i = std::min(static_cast<size_t>(it - cumulative_.begin()), vertices_.size() - 1);
  const Eigen::Vector3d d = vertices_[i] - vertices_[i - 1];
  return d.head<2>().norm() < 1e-9;
}

}  // namespace uavloc::sim
