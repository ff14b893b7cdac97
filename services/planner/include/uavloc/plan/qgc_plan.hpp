#pragma once
// Flight plans for the real drone from the same mission path the simulator flies (sim::MissionPath):
// takeoff at HOME to h + h0, a waypoint at every corner of the vertical scans at h + h0 relative to
// HOME, return to HOME (RTL, which lands). Two formats an autopilot ground station loads:
//  - QGroundControl `.plan` (JSON, mission version 2, SimpleItems in MAV_FRAME_GLOBAL_RELATIVE_ALT);
//  - QGC WPL 110 `.waypoints` (tab-separated; line 0 is HOME in absolute altitude, as ArduPilot's
//    Mission Planner writes it).
// Pure: no I/O, the strings are returned.
#include <string>
#include <vector>

#include "uavloc/mavlink/geodesy.hpp"
#include "uavloc/mavlink/mavlink.hpp"
#include "uavloc/sim/mission_path.hpp"

namespace uavloc::plan {

struct PlanItem {
  uint16_t command;  // MAV_CMD
  uint8_t frame;     // MAV_FRAME
  double params[7];  // param1..4, lat, lon, alt (alt relative to HOME in the relative frame)
};

struct Plan {
  geo::Geodetic home;  // AMSL altitude
  double cruise_speed_mps = 10;
  double hover_speed_mps = 3;
  std::vector<PlanItem> items;
};

// Takeoff, the path's airborne corners, RTL.
Plan build_plan(const sim::MissionPath& path, const geo::Geodetic& home, double cruise_speed_mps,
                double climb_rate_mps);

std::string to_qgc_plan_json(const Plan& p);
std::string to_wpl110(const Plan& p);

}  // namespace uavloc::plan
