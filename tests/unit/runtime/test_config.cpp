#include <gtest/gtest.h>

#include <fstream>

#include "uavloc/runtime/config.hpp"

namespace uavloc::config {
namespace {

std::string testbed_text() {
  std::ifstream in(std::string(UAVLOC_SOURCE_DIR) + "/deploy/config/paper-testbed.pbtxt");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string error_of(const std::string& text) {
  try {
    parse(text, "site.pbtxt");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, EmbeddedDefaultIsThePaperTestbed) {
  const auto c = load("");
  ASSERT_EQ(c.gd_size(), 10);
  EXPECT_EQ(c.gd(0).id(), "GD1");
  EXPECT_DOUBLE_EQ(c.gd(0).y_m(), -26);
  EXPECT_DOUBLE_EQ(c.gd(6).x_m(), 75);
  EXPECT_DOUBLE_EQ(c.mission().altitude_m(), 20);
  EXPECT_DOUBLE_EQ(gd_height_m(c, c.gd(3)), 1.0);
  // HOME midway between GD4 and GD5.
  EXPECT_DOUBLE_EQ((c.gd(3).x_m() + c.gd(4).x_m()) / 2, 0);
  // The embedded text is the file in deploy/config.
  EXPECT_EQ(std::string(embedded_default_text()), testbed_text());
}

TEST(Config, FindDroneByIdOrNull) {
  const auto c = parse(testbed_text() + "drone { id: \"drone2\" mavlink_url: \"udpin://127.0.0.1:14560\" sysid: 2 }\n",
                       "site.pbtxt");
  ASSERT_NE(find_drone(c, "drone2"), nullptr);
  EXPECT_EQ(find_drone(c, "drone2")->sysid(), 2u);
  EXPECT_EQ(find_drone(c, "drone1"), &c.drone(0));
  EXPECT_EQ(find_drone(c, "drone3"), nullptr);
  EXPECT_EQ(find_drone(c, ""), nullptr);
}

TEST(Config, PaperGammasFollowAltitude) {
  auto c = load("");
  EXPECT_DOUBLE_EQ(gamma_d_m(c), 0.8);
  EXPECT_DOUBLE_EQ(gamma_h_m(c), 0.15);
  c.mutable_mission()->set_altitude_m(10);
  EXPECT_DOUBLE_EQ(gamma_d_m(c), 0.6);
  c.mutable_mission()->set_altitude_m(30);
  EXPECT_DOUBLE_EQ(gamma_h_m(c), 0.2);
  c.mutable_mission()->set_altitude_m(25);
  EXPECT_NEAR(gamma_d_m(c), 1.0, 1e-12);
  c.mutable_error_model()->set_gamma_d_m(0.3);
  EXPECT_DOUBLE_EQ(gamma_d_m(c), 0.3);
}

TEST(Config, SyntaxErrorNamesFileAndLine) {
  const auto e = error_of("home { lat_deg: 1 lon_deg: 2 alt_m: 3 }\ngd { id: \"A\" uwb_address: }\n");
  EXPECT_NE(e.find("site.pbtxt:2:"), std::string::npos) << e;
}

TEST(Config, UnknownFieldIsAnErrorNamingIt) {
  const auto e = error_of("home { lat_deg: 1 lon_deg: 2 alt_m: 3 }\n\nmission { altitud_m: 20 }\n");
  EXPECT_NE(e.find("site.pbtxt:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("altitud_m"), std::string::npos) << e;
}

TEST(Config, DuplicateAddressNamesLineFieldAndOtherGd) {
  const auto e = error_of(
      "home { lat_deg: 1 lon_deg: 2 alt_m: 3 }\n"
      "gd { id: \"A\" uwb_address: 0x10 x_m: 0 y_m: 0 }\n"
      "gd { id: \"B\" uwb_address: 0x10 x_m: 1 y_m: 0 }\n");
  EXPECT_NE(e.find("site.pbtxt:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("gd[1].uwb_address"), std::string::npos) << e;
  EXPECT_NE(e.find("0x0010"), std::string::npos) << e;
  EXPECT_NE(e.find("also A"), std::string::npos) << e;
}

TEST(Config, BadValuesAreRejectedWithTheirField) {
  EXPECT_NE(error_of("home { lat_deg: 100 lon_deg: 2 alt_m: 3 }\ngd { id: \"A\" uwb_address: 1 x_m: 0 y_m: 0 }")
                .find("home.lat_deg"),
            std::string::npos);
  const auto e = error_of(
      "home { lat_deg: 1 lon_deg: 2 alt_m: 3 }\n"
      "gd { id: \"A\" uwb_address: 1 x_m: 0 y_m: 0 }\n"
      "mission {\n  altitude_m: -5\n}\n");
  EXPECT_NE(e.find("site.pbtxt:4:"), std::string::npos) << e;
  EXPECT_NE(e.find("mission.altitude_m"), std::string::npos) << e;
  EXPECT_NE(error_of("home { lat_deg: 1 lon_deg: 2 alt_m: 3 }\ngd { id: \"A\" uwb_address: 70000 x_m: 0 y_m: 0 }")
                .find("16 bits"),
            std::string::npos);
  EXPECT_NE(error_of("home { lat_deg: 1 lon_deg: 2 alt_m: 3 }\ngd { id: \"A\" uwb_address: 1 y_m: 0 }")
                .find("gd[0].x_m: required"),
            std::string::npos);
  EXPECT_NE(error_of("home { lat_deg: 1 lon_deg: 2 alt_m: 3 }").find("at least one ground device"),
            std::string::npos);
}

// Issue 15: NaN and infinities anywhere, and strings that are not printable UTF-8, are errors
// naming file, line and field (a NaN passes every range check by comparing false).
TEST(Config, NonFiniteNumbersAndBadStringsAreRejectedWhereverTheyAre) {
  const std::string gd = "gd { id: \"A\" uwb_address: 1 x_m: 0 y_m: 0 }\n";
  const std::string home = "home { lat_deg: 1 lon_deg: 2 alt_m: 3 }\n";
  struct Case {
    std::string text, where;
  };
  const Case cases[] = {
      {"home { lat_deg: nan lon_deg: 2 alt_m: 3 }\n" + gd, "site.pbtxt:1:8: home.lat_deg: must be a finite number"},
      {home + "gd { id: \"A\" uwb_address: 1 x_m: 0 y_m: 0 z_m: nan }\n", "site.pbtxt:2:"},
      {home + "gd { id: \"A\" uwb_address: 1 x_m: inf y_m: 0 }\n", "gd[0].x_m: must be a finite number"},
      {home + gd + "gd { id: \"B\" uwb_address: 2 x_m: 1 y_m: -inf }\n", "gd[1].y_m: must be a finite number"},
      {home + gd + "localizer { max_pose_gap_s: nan }\n", "localizer.max_pose_gap_s: must be a finite number"},
      {home + gd + "error_model { range_bias_sigma_m: inf }\n", "error_model.range_bias_sigma_m"},
      {home + "gd { id: \"A\\xff\" uwb_address: 1 x_m: 0 y_m: 0 }\n", "gd[0].id: must be printable UTF-8"},
      {home + "gd { id: \"A\\nB\" uwb_address: 1 x_m: 0 y_m: 0 }\n", "gd[0].id: must be printable UTF-8"},
      {home + gd + "mission { mission_id: \"m\\xc0\\xaf\" }\n", "mission.mission_id: must be printable UTF-8"},
  };
  for (const auto& c : cases) {
    const auto e = error_of(c.text);
    EXPECT_NE(e.find(c.where), std::string::npos) << "config:\n" << c.text << "error: " << e;
  }
  // Printable UTF-8 beyond ASCII is fine.
  EXPECT_EQ(error_of(home + "gd { id: \"Gr\u00fcn-\u00e9\" uwb_address: 1 x_m: 0 y_m: 0 }\n"), "");
}

TEST(Config, MissingFileIsAClearError) {
  try {
    load("/nonexistent/site.pbtxt");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/site.pbtxt: cannot open"), std::string::npos);
  }
}

TEST(Config, DefaultDroneWhenNoneConfigured) {
  const auto c = parse("home { lat_deg: 1 lon_deg: 2 alt_m: 3 }\ngd { id: \"A\" uwb_address: 1 x_m: 0 y_m: 0 }", "x");
  ASSERT_EQ(c.drone_size(), 1);
  EXPECT_EQ(c.drone(0).id(), "drone1");
  EXPECT_EQ(c.drone(0).mavlink_url(), "udpin://127.0.0.1:14550");
}

}  // namespace
}  // namespace uavloc::config
