#pragma once
// The paper's static path: vertical scans (along y) joined by horizontal legs over the deployment
// area, starting and ending at the launch point (home_xy: HOME, the ENU origin, unless the
// simulation launches elsewhere), flown at altitude h0 + h: takeoff climb at the launch point, the
// scans, return to it, descent. Pure geometry; sampled by path length.
#include <Eigen/Core>
#include <vector>

namespace uavloc::sim {

struct PathParams {
  double x_min_m = -20, x_max_m = 80, y_min_m = -50, y_max_m = 50;
  double scan_spacing_m = 10;
  double altitude_m = 20;   // h, above the GD antennas
  double gd_height_m = 1;   // h0
  Eigen::Vector2d home_xy = Eigen::Vector2d::Zero();  // the launch point (ENU about HOME)
};

class MissionPath {
 public:
  explicit MissionPath(const PathParams& p);

  // Corner points, the launch point on the ground first and last (ENU, z up).
  const std::vector<Eigen::Vector3d>& vertices() const { return vertices_; }
  double length_m() const { return cumulative_.back(); }
  // Position after travelling s metres along the path (clamped to [0, length]).
  Eigen::Vector3d at(double s_m) const;
  // Whether the path at s is a vertical segment (takeoff climb or landing descent).
  bool vertical_at(double s_m) const;
  // The x of every vertical scan, in flight order.
  const std::vector<double>& scan_xs() const { return scan_xs_; }

 private:
  std::vector<Eigen::Vector3d> vertices_;
  std::vector<double> cumulative_;  // path length at each vertex
  std::vector<double> scan_xs_;
};

// Time along a path: horizontal segments at speed_mps, vertical ones (takeoff, landing) at
// climb_rate_mps. Maps flight time to path length, so the drone's true position at any time t is
// path.at(timeline.s_at(t)).
class PathTimeline {
 public:
  PathTimeline(const MissionPath& path, double speed_mps, double climb_rate_mps);
  double duration_s() const { return t_.back(); }
  double s_at(double t_s) const;  // clamped to [0, length]

 private:
  std::vector<double> s_, t_;  // at each vertex
};

// Drone `index` of `count` splitting the area: the scans of `p` are dealt in contiguous blocks
// (the first `scans % count` drones get one more), each drone flying its own block from and back
// to the shared HOME. Throws std::invalid_argument when there are more drones than scans.
PathParams split_area(const PathParams& p, int count, int index);

}  // namespace uavloc::sim
