#include "uavloc/plan/qgc_plan.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

namespace uavloc::plan {
namespace {

std::string num(double v) {
  if (!std::isfinite(v)) return "0";
  char b[40];
  std::snprintf(b, sizeof b, "%.12g", v);
  return b;
}

}  // namespace

Plan build_plan(const sim::MissionPath& path, const geo::Geodetic& home, double cruise_speed_mps,
                double climb_rate_mps) {
  Plan p;
  p.home = home;
  p.cruise_speed_mps = cruise_speed_mps;
  p.hover_speed_mps = climb_rate_mps;
  const geo::EnuFrame enu(home);
  const auto& v = path.vertices();
  // vertices: HOME ground, HOME air, scan corners..., HOME air, HOME ground.
  const double alt_rel_m = v.size() > 1 ? v[1].z() : 0;
  p.items.push_back({MAV_CMD_NAV_TAKEOFF, MAV_FRAME_GLOBAL_RELATIVE_ALT,
                     {0, 0, 0, std::numeric_limits<double>::quiet_NaN(), home.lat_deg, home.lon_deg, alt_rel_m}});
  for (size_t i = 2; i + 2 < v.size(); ++i) {
    const geo::Geodetic g = enu.to_geodetic(Eigen::Vector3d(v[i].x(), v[i].y(), 0));
    p.items.push_back({MAV_CMD_NAV_WAYPOINT, MAV_FRAME_GLOBAL_RELATIVE_ALT,
                       {0, 0, 0, std::numeric_limits<double>::quiet_NaN(), g.lat_deg, g.lon_deg, v[i].z()}});
  }
  p.items.push_back({MAV_CMD_NAV_RETURN_TO_LAUNCH, MAV_FRAME_MISSION, {0, 0, 0, 0, 0, 0, 0}});
  return p;
}

std::string to_qgc_plan_json(const Plan& p) {
  std::string o;
  o += "{\n  \"fileType\": \"Plan\",\n  \"version\": 1,\n  \"groundStation\": \"QGroundControl\",\n";
  o += "  \"mission\": {\n    \"version\": 2,\n    \"firmwareType\": " + std::to_string(MAV_AUTOPILOT_ARDUPILOTMEGA) +
       ",\n    \"vehicleType\": " + std::to_string(MAV_TYPE_QUADROTOR) + ",\n    \"cruiseSpeed\": " +
       num(p.cruise_speed_mps) + ",\n    \"hoverSpeed\": " + num(p.hover_speed_mps) +
       ",\n    \"plannedHomePosition\": [" + num(p.home.lat_deg) + ", " + num(p.home.lon_deg) + ", " +
       num(p.home.alt_m) + "],\n    \"items\": [\n";
  for (size_t i = 0; i < p.items.size(); ++i) {
    const auto& it = p.items[i];
    o += "      {\n        \"type\": \"SimpleItem\",\n        \"command\": " + std::to_string(it.command) +
         ",\n        \"frame\": " + std::to_string(it.frame) + ",\n        \"params\": [";
    for (int k = 0; k < 7; ++k) {
      o += (k ? ", " : "") + (std::isnan(it.params[k]) ? std::string("null") : num(it.params[k]));
    }
    o += "],\n        \"autoContinue\": true,\n        \"doJumpId\": " + std::to_string(i + 1) + "\n      }" +
         (i + 1 < p.items.size() ? ",\n" : "\n");
  }
  o += "    ]\n  },\n";
  o += "  \"geoFence\": {\n    \"version\": 2,\n    \"circles\": [],\n    \"polygons\": []\n  },\n";
  o += "  \"rallyPoints\": {\n    \"version\": 2,\n    \"points\": []\n  }\n}\n";
  return o;
}

std::string to_wpl110(const Plan& p) {
  // INDEX CURRENT FRAME COMMAND P1 P2 P3 P4 LAT LON ALT AUTOCONTINUE; line 0: HOME (AMSL).
  std::string o = "QGC WPL 110\n";
  auto line = [&](size_t idx, bool current, unsigned frame, unsigned cmd, const double* prm) {
    o += std::to_string(idx) + "\t" + (current ? "1" : "0") + "\t" + std::to_string(frame) + "\t" +
         std::to_string(cmd);
    for (int k = 0; k < 7; ++k) o += "\t" + num(std::isnan(prm[k]) ? 0.0 : prm[k]);
    o += "\t1\n";
  };
  const double home[7] = {0, 0, 0, 0, p.home.lat_deg, p.home.lon_deg, p.home.alt_m};
  line(0, true, MAV_FRAME_GLOBAL, MAV_CMD_NAV_WAYPOINT, home);
  for (size_t i = 0; i < p.items.size(); ++i) {
    line(i + 1, false, p.items[i].frame, p.items[i].command, p.items[i].params);
  }
  return o;
}

}  // namespace uavloc::plan
