#pragma once
// Mission progress: how far along the planned path (the simulator's and the planner's
// sim::MissionPath, rebuilt from MissionState) a drone is, from its reported positions.
//
// The path crosses itself (the return leg to HOME crosses the scans; takeoff and landing are both
// at HOME), so the nearest point of the whole path is ambiguous. A PathProgress therefore tracks:
// the first position is matched against the whole path, every later one only within a window
// around the previous match (a little behind, up to kMaxAdvance_m plus the distance flown ahead),
// so progress follows the flight order. Not thread-safe; one per drone.
#include <cstdint>
#include <optional>

#include "uavloc/dashboard/snapshot.hpp"
#include "uavloc/sim/mission_path.hpp"

namespace uavloc::dashboard {

// The path of a mission (HOME is the ENU origin); nullopt when has_area(m) is false.
std::optional<sim::MissionPath> mission_path(const MissionView& m);

class PathProgress {
 public:
  static constexpr double kMaxBehind_m = 5.0;
  static constexpr double kMaxAdvance_m = 30.0;

  explicit PathProgress(sim::MissionPath path) : path_(std::move(path)) {}

  // Matches a position (ENU metres, with its stamp) and returns the distance flown along the path.
  double update(double x_m, double y_m, double z_m, int64_t stamp_ns);
  double progress_m() const { return s_m_.value_or(0.0); }
  double length_m() const { return path_.length_m(); }
  // Seconds to fly the rest of the path: at the observed progress rate once the drone has
  // covered at least 10 m over 5 s of stamps since the first match, else at nominal_speed_mps
  // (NaN when that is not positive).
  double remaining_s(double nominal_speed_mps) const;
  const sim::MissionPath& path() const { return path_; }

 private:
  sim::MissionPath path_;
  std::optional<double> s_m_;
  double first_s_m_ = 0;
  int64_t first_ns_ = 0;
  int64_t last_ns_ = 0;
};

}  // namespace uavloc::dashboard
