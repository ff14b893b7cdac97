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
  PathParams path;  // the whole area (split_area for one drone's share)
  double speed_mps = 10, climb_rate_mps = 3, waypoint_interval_m = 1;
  ErrorParams errors;
  RangeModelParams link;
  PansParams pans;
  double link_loss_start_s = 0, link_loss_duration_s = 0;
  unsigned drones = 1;
};

// Copies the effective instrumental settings into the link model (call after changing errors).
inline void sync_link(SimSettings& s) {
  s.link.eps_s_m = s.errors.eff_eps_s();
  s.link.white = s.errors.mode == NoiseMode::kWhite;
}

}  // namespace uavloc::sim
