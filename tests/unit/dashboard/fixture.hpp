#pragma once
// Shared test data: the fixed snapshot behind the golden files, and the golden-file check.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "uavloc/dashboard/snapshot.hpp"

namespace uavloc::dashboard::test {

inline EstimateView estimate(double x, double y, double bound, uint32_t n, EstimateStatus st,
                             std::string reason = {},
                             int64_t stamp_ns = 1'700'000'100'000'000'000) {
  EstimateView e;
  e.x_m = x;
  e.y_m = y;
  e.bound_m = bound;
  e.n = n;
  e.status = st;
  e.reason = std::move(reason);
  e.stamp_ns = stamp_ns;
  return e;
}

inline GdView gd(std::string id, double x, double y, double z = 1.0) {
  GdView g;
  g.gd_id = std::move(id);
  g.truth_known = true;
  g.truth_x_m = x;
  g.truth_y_m = y;
  g.truth_z_m = z;
  return g;
}

// Deliberately unsorted; errors are left for finalize() to compute. Coordinates are chosen so that
// every error is exact in binary: lsq errors 0.625 (GD1), 5 (GD2), 1.25 (GD10), GD11 has no truth.
inline Snapshot fixed_snapshot() {
  Snapshot s;
  s.taken_ns = 1'700'000'123'456'789'000;
  s.mission.known = true;
  s.mission.mission_id = "paper-testbed";
  s.mission.phase = MissionPhase::kDone;
  s.mission.altitude_m = 20;
  s.mission.gd_height_m = 1;
  s.mission.speed_mps = 10;
  s.mission.gd_count = 4;
  s.mission.eps_s_m = 0.1;
  s.mission.gamma_d_m = 0.8;
  s.mission.gamma_h_m = 0.15;
  s.mission.stamp_ns = 1'700'000'000'000'000'000;
  s.mission.scan_spacing_m = 10;
  s.mission.area_x_min_m = -20;
  s.mission.area_x_max_m = 80;
  s.mission.area_y_min_m = -50;
  s.mission.area_y_max_m = 50;

  GdView g10 = gd("GD10", 60, 26);
  g10.estimates["lsq"] = estimate(60.75, 27, 2.5, 300, EstimateStatus::kFinal);
  GdView g2 = gd("GD2", 30, -26);
  g2.estimates["lsq"] = estimate(33, -22, kNaN, 14, EstimateStatus::kProvisional);
  g2.estimates["robust"] = estimate(kNaN, kNaN, kNaN, 14, EstimateStatus::kFailed,
                                    "singular geometry: \"collinear\"\nwaypoints");
  GdView g1 = gd("GD1", 0, -26);
  g1.estimates["lsq"] = estimate(0.375, -25.5, 1.25, 120, EstimateStatus::kFinal);
  g1.estimates["robust"] = estimate(0, -26.125, 0.5, 120, EstimateStatus::kFinal);
  g1.estimates["robust"].cov_xx_m2 = 0.25;  // a 95 % ellipse tilted by the correlation
  g1.estimates["robust"].cov_xy_m2 = 0.125;
  g1.estimates["robust"].cov_yy_m2 = 0.0625;
  g1.last_range_ns = 1'700'000'123'000'000'000;
  g2.last_range_ns = 1'700'000'120'400'000'000;
  g10.last_range_ns = 1'700'000'101'400'000'000;
  GdView g3 = gd("GD3", 60, -26);
  g3.estimates["lsq"] =
      estimate(kNaN, kNaN, kNaN, 3, EstimateStatus::kInsufficient, "3 waypoints < 4 needed");
  GdView g11;  // estimated but not in GroundTruth
  g11.gd_id = "GD11";
  g11.estimates["lsq"] = estimate(10, 10, 3, 50, EstimateStatus::kFinal);
  s.gds = {g10, g2, g11, g1, g3};

  DroneView d2;
  d2.drone_id = "drone2";
  d2.x_m = -3.5;
  d2.y_m = 40;
  d2.z_m = 0;
  d2.link = LinkState::kLost;
  d2.fix_type = 0;
  d2.stamp_ns = 1'700'000'050'000'000'000;
  DroneView d1;
  d1.drone_id = "drone1";
  d1.x_m = 12.5;
  d1.y_m = -4.25;
  d1.z_m = 21;
  d1.link = LinkState::kOk;
  d1.fix_type = 3;
  d1.stamp_ns = 1'700'000'123'400'000'000;
  d1.progress_m = 250;
  d1.path_length_m = 1000;
  d1.remaining_s = 75;
  d1.track = {{0, 0}, {-20, -50}, {-20, 50}, {-10, 50}, {-10, 0}, {12.5, -4.25}};
  s.drones = {d2, d1};

  ServiceView uwb;
  uwb.service = "gateway-uwb@pi:7";
  uwb.kind = "gateway-uwb";
  uwb.alive = false;
  uwb.state = ServiceState::kStopping;
  uwb.counters = {{"published", 1200}, {"parse_errors", 3}};
  uwb.last_error = std::string("tty\x01 closed \xff", 13);  // a control character, invalid UTF-8
  uwb.stamp_ns = 1'700'000'120'000'000'000;
  uwb.pid = 7;
  ServiceView loc;
  loc.service = "localizer@station:42";
  loc.kind = "localizer";
  loc.alive = true;
  loc.state = ServiceState::kRunning;
  loc.counters = {{"estimates_out", 57}, {"ranges_in", 1234}};
  loc.stamp_ns = 1'700'000'123'000'000'000;
  loc.pid = 42;
  s.services = {loc, uwb};
  return s;
}

inline Snapshot finalized(Snapshot s) {
  finalize(s);
  return s;
}

// Compares `actual` with golden/<name>; with UAVLOC_UPDATE_GOLDEN=1 rewrites the file instead.
inline void expect_golden(const std::string& actual, const std::string& name) {
  const std::string path = std::string(UAVLOC_DASHBOARD_GOLDEN_DIR) + "/" + name;
  const char* update = std::getenv("UAVLOC_UPDATE_GOLDEN");
  if (update != nullptr && std::string(update) == "1") {
    std::ofstream(path, std::ios::binary) << actual;
    std::cerr << "updated " << path << "\n";
    return;
  }
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in.good()) << path << " is missing; create it with UAVLOC_UPDATE_GOLDEN=1";
  std::stringstream expected;
  expected << in.rdbuf();
  EXPECT_EQ(actual, expected.str()) << "differs from " << path
                                    << " (regenerate with UAVLOC_UPDATE_GOLDEN=1 if intended)";
}

}  // namespace uavloc::dashboard::test
