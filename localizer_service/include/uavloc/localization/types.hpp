#pragma once
// Domain types of the localizer (STYLE 13): plain structs with Eigen inside, mapped from the DDS
// samples at the edge (localizer_service/main.cpp). All positions are local ENU metres about HOME,
// all stamps UTC nanoseconds of the station clock.
#include <Eigen/Core>

#include <cstdint>
#include <string>

namespace uavloc::localization {

// One drone pose. `usable` is false when the autopilot had no fix or the link was lost: such a
// pose is kept (it tells the associator the drone position is unknown there) but never used.
struct Pose {
  int64_t stamp_ns = 0;
  Eigen::Vector3d enu_m = Eigen::Vector3d::Zero();
  bool usable = false;
};

// One UWB distance between a drone and a GD.
struct Range {
  std::string drone_id;
  std::string gd_id;
  int64_t stamp_ns = 0;
  double slant_m = 0;
  uint8_t quality = 100;  // 0..100
};

// A range paired with the drone position at the range's time: the input of every algorithm.
struct Measurement {
  std::string gd_id;
  std::string drone_id;
  int64_t stamp_ns = 0;         // the range's stamp
  Eigen::Vector3d waypoint_m;   // drone ENU position interpolated at the range's time
  double slant_m = 0;
  double ground_m = 0;          // sqrt(max(0, s^2 - (z - z_gd)^2)): distance on the GD's plane
  // Drone velocity between the bracketing poses (zero when unknown): lets the localizer re-time a
  // measurement by a small UWB-to-pose offset dt (waypoint + velocity * dt) without re-associating.
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
};

// The canonical order of a GD's measurements: (stamp, drone, slant, waypoint). The localizer sorts
// by it before computing, so the estimates do not depend on the arrival order.
bool canonical_less(const Measurement& a, const Measurement& b);

// Ground distance of a slant range measured from height `waypoint_z_m` to a GD at `gd_z_m`.
// Noise can make s < |dz|; the result is then 0 (useless for ground-distance selection).
double ground_distance_m(double slant_m, double waypoint_z_m, double gd_z_m);

}  // namespace uavloc::localization
