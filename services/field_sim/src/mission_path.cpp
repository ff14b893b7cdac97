#include "uavloc/sim/mission_path.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace uavloc::sim {

MissionPath::MissionPath(const PathParams& p) {
  if (!(p.scan_spacing_m > 0) || !(p.x_max_m >= p.x_min_m) || !(p.y_max_m > p.y_min_m)) {
    throw std::invalid_argument("mission path: need scan spacing > 0, x_max >= x_min and y_max > y_min");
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

PathTimeline::PathTimeline(const MissionPath& path, double speed_mps, double climb_rate_mps) {
  if (!(speed_mps > 0) || !(climb_rate_mps > 0)) throw std::invalid_argument("path timeline: speeds must be > 0");
  const auto& v = path.vertices();
  s_.push_back(0);
  t_.push_back(0);
  for (size_t i = 1; i < v.size(); ++i) {
    const Eigen::Vector3d d = v[i] - v[i - 1];
    const double len = d.norm();
    const bool vertical = d.head<2>().norm() < 1e-9;
    s_.push_back(s_.back() + len);
    t_.push_back(t_.back() + len / (vertical ? climb_rate_mps : speed_mps));
  }
}

double PathTimeline::s_at(double t_s) const {
  if (t_s <= 0) return 0;
  if (t_s >= t_.back()) return s_.back();
  const auto it = std::upper_bound(t_.begin(), t_.end(), t_s);
  const size_t i = static_cast<size_t>(it - t_.begin());
  const double seg = t_[i] - t_[i - 1];
  return s_[i - 1] + (seg > 0 ? (t_s - t_[i - 1]) / seg : 0) * (s_[i] - s_[i - 1]);
}

PathParams split_area(const PathParams& p, int count, int index) {
  const MissionPath whole(p);
  const int scans = static_cast<int>(whole.scan_xs().size());
  if (count < 1 || index < 0 || index >= count) throw std::invalid_argument("split_area: need 0 <= index < count");
  if (count > scans) {
    throw std::invalid_argument("split_area: " + std::to_string(count) + " drones but only " + std::to_string(scans) +
                                " scans");
  }
  const int base = scans / count, extra = scans % count;
  const int first = index * base + std::min(index, extra);
  const int n = base + (index < extra ? 1 : 0);
  PathParams q = p;
  q.x_min_m = whole.scan_xs()[static_cast<size_t>(first)];
  q.x_max_m = whole.scan_xs()[static_cast<size_t>(first + n - 1)];
  return q;
}

}  // namespace uavloc::sim
