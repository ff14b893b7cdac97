#pragma once
// The simulator's settings as plain structs (no protobuf): what sim_config.hpp fills from the
// station config and what Flight runs on.
#include "uavloc/sim/error_sources.hpp"
#include "uavloc/sim/link_model.hpp"
#include "uavloc/sim/mission_path.hpp"

namespace uavloc::sim {

struct PansParams {
  unsigned max_anchors = 4;
  double epoch_hz = 10;
  double uart_latency_ms = 0;
};

struct SimSettings {
  double h_m = 20;
  // The whole area (split_area for one drone's share). path.home_xy is the LAUNCH point, where the
  // drone takes off and lands: HOME (0, 0) unless the config's simulation.launch_east_m /
  // launch_north_m move it (HOME stays the ENU origin the poses are reported about).
  PathParams path;
  double speed_mps = 10, climb_rate_mps = 3, waypoint_interval_m = 1;
  ErrorParams errors;
  RangeModelParams link;
  PansParams pans;
  double link_loss_start_s = 0, link_loss_duration_s = 0;
  unsigned drones = 1;
  // The drone stands on the ground at the launch point for this long before takeoff and again
  // after landing, streaming poses (with their GPS error) and UWB epochs all the while.
  double ground_dwell_s = 0;
  // The HOME the simulated autopilot reports (HOME_POSITION): the launch point when true (what a
  // real autopilot does: HOME is where it was armed), else the config's HOME.
  bool autopilot_home_at_launch = false;
};

// The launch point in ENU about HOME, on the ground (z = 0).
inline Eigen::Vector3d launch_point(const SimSettings& s) {
  return Eigen::Vector3d(s.path.home_xy.x(), s.path.home_xy.y(), 0);
}

// Where the simulated autopilot's reported HOME is, in ENU about the config's HOME.
inline Eigen::Vector3d autopilot_home_enu(const SimSettings& s) {
  return s.autopilot_home_at_launch ? launch_point(s) : Eigen::Vector3d::Zero();
}

// Copies the effective instrumental settings into the link model (call after changing errors).
inline void sync_link(SimSettings& s) {
  s.link.eps_s_m = s.errors.eff_eps_s();
  s.link.white = s.errors.mode == NoiseMode::kWhite;
}

}  // namespace uavloc::sim
