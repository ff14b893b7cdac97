// Flight plans: items from the mission path, WPL 110 line format, .plan fields (the JSON itself is
// parsed by check_plan_json.py against the executable's output).
#include <gtest/gtest.h>

#include <sstream>

#include "uavloc/plan/qgc_plan.hpp"

namespace uavloc::plan {
namespace {

const geo::Geodetic kHome{43.1107, 12.3892, 300};

TEST(Plan, TakeoffScanCornersAtHPlusH0AndReturnToHome) {
  const sim::MissionPath path(sim::PathParams{});
  const Plan p = build_plan(path, kHome, 10, 3);
  ASSERT_EQ(p.items.size(), 1 + 22 + 1u);  // takeoff, 11 scans x 2 corners, RTL
  EXPECT_EQ(p.items.front().command, MAV_CMD_NAV_TAKEOFF);
  EXPECT_DOUBLE_EQ(p.items.front().params[6], 21);
  EXPECT_EQ(p.items.back().command, MAV_CMD_NAV_RETURN_TO_LAUNCH);
  const geo::EnuFrame enu(kHome);
  for (size_t i = 1; i + 1 < p.items.size(); ++i) {
    const auto& it = p.items[i];
    EXPECT_EQ(it.command, MAV_CMD_NAV_WAYPOINT);
    EXPECT_EQ(it.frame, MAV_FRAME_GLOBAL_RELATIVE_ALT);
    EXPECT_DOUBLE_EQ(it.params[6], 21);  // h + h0 relative to HOME
    // Back to ENU: the path's corners.
    const Eigen::Vector3d e = enu.to_enu(geo::Geodetic{it.params[4], it.params[5], kHome.alt_m});
    EXPECT_NEAR(e.x(), path.vertices()[i + 1].x(), 0.01);
    EXPECT_NEAR(e.y(), path.vertices()[i + 1].y(), 0.01);
  }
}

TEST(Plan, Wpl110LineFormat) {
  const Plan p = build_plan(sim::MissionPath(sim::PathParams{}), kHome, 10, 3);
  std::istringstream in(to_wpl110(p));
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "QGC WPL 110");
  size_t index = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    std::string tok;
    while (std::getline(ls, tok, '\t')) f.push_back(tok);
    ASSERT_EQ(f.size(), 12u) << line;  // INDEX CURRENT FRAME CMD P1..P4 LAT LON ALT AUTOCONTINUE
    EXPECT_EQ(std::stoul(f[0]), index);
    EXPECT_EQ(f[1], index == 0 ? "1" : "0");
    EXPECT_EQ(f[11], "1");
    for (size_t k = 4; k < 11; ++k) EXPECT_NO_THROW((void)std::stod(f[k])) << line;
    if (index == 0) {  // HOME, absolute altitude
      EXPECT_EQ(f[2], "0");
      EXPECT_EQ(f[3], "16");
      EXPECT_DOUBLE_EQ(std::stod(f[10]), 300);
    }
    ++index;
  }
  EXPECT_EQ(index, p.items.size() + 1);
}

TEST(Plan, JsonHasTheFieldsQgcRequires) {
  const Plan p = build_plan(sim::MissionPath(sim::PathParams{}), kHome, 10, 3);
  const std::string j = to_qgc_plan_json(p);
  for (const char* key : {"\"fileType\": \"Plan\"", "\"groundStation\"", "\"mission\"", "\"firmwareType\"",
                          "\"vehicleType\"", "\"cruiseSpeed\"", "\"hoverSpeed\"", "\"plannedHomePosition\"",
                          "\"items\"", "\"geoFence\"", "\"rallyPoints\""}) {
    EXPECT_NE(j.find(key), std::string::npos) << key;
  }
  size_t items = 0;
  for (size_t at = 0; (at = j.find("\"type\": \"SimpleItem\"", at)) != std::string::npos; ++at) ++items;
  EXPECT_EQ(items, p.items.size());
}

}  // namespace
}  // namespace uavloc::plan
