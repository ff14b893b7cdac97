#include <gtest/gtest.h>

#include "uavloc/sim/mission_path.hpp"

namespace uavloc::sim {
namespace {

TEST(MissionPath, PaperTestbedGeometry) {
  const MissionPath p(PathParams{});  // defaults: the paper's area, 10 m spacing, h = 20, h0 = 1
  ASSERT_EQ(p.scan_xs().size(), 11u);
  EXPECT_DOUBLE_EQ(p.scan_xs().front(), -20);
  EXPECT_DOUBLE_EQ(p.scan_xs().back(), 80);
  // Starts and ends on the ground at HOME.
  EXPECT_EQ(p.at(0), Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(p.at(p.length_m()), Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(p.at(1e9), Eigen::Vector3d(0, 0, 0));
  // Climb 21 m, to the first scan's start, 11 scans of 100 m, 10 legs of 10 m, back, descend 21 m.
  const double to_start = std::hypot(20.0, 50.0), back = std::hypot(80.0, 50.0);
  EXPECT_NEAR(p.length_m(), 21 + to_start + 11 * 100 + 10 * 10 + back + 21, 1e-9);
  // At altitude h0 + h in between, and first scan flies north at x = -20.
  EXPECT_NEAR(p.at(21 + to_start + 50).z(), 21, 1e-12);
  EXPECT_NEAR(p.at(21 + to_start + 50).x(), -20, 1e-12);
  EXPECT_NEAR(p.at(21 + to_start + 50).y(), 0, 1e-9);
  // Second scan flies south at x = -10.
  EXPECT_NEAR(p.at(21 + to_start + 100 + 10 + 25).y(), 25, 1e-9);
  EXPECT_NEAR(p.at(21 + to_start + 100 + 10 + 25).x(), -10, 1e-9);
  EXPECT_TRUE(p.vertical_at(5));
  EXPECT_FALSE(p.vertical_at(21 + 5));
  EXPECT_TRUE(p.vertical_at(p.length_m() - 1));
}

TEST(MissionPath, LastScanOnTheAreaEdgeWhenSpacingDoesNotDivide) {
  PathParams pp;
  pp.scan_spacing_m = 30;
  const MissionPath p(pp);
  EXPECT_EQ(p.scan_xs(), (std::vector<double>{-20, 10, 40, 70, 80}));
}

TEST(MissionPath, ContinuousAndParameterisedByLength) {
  const MissionPath p(PathParams{});
  for (double s = 0; s + 1 < p.length_m(); s += 0.5) {
    // A 0.5 m step along the path moves 0.5 m, less only where it cuts a corner; never a jump.
    const double chord = (p.at(s + 0.5) - p.at(s)).norm();
    EXPECT_LE(chord, 0.5 + 1e-9) << s;
    EXPECT_GT(chord, 0.1) << s;
  }
}

TEST(MissionPath, RejectsBadParameters) {
  PathParams pp;
  pp.scan_spacing_m = 0;
  EXPECT_THROW(MissionPath{pp}, std::invalid_argument);
}

}  // namespace
}  // namespace uavloc::sim

namespace uavloc::sim {
namespace {

TEST(PathTimeline, HorizontalAtSpeedVerticalAtClimbRate) {
  const MissionPath p(PathParams{});
  const PathTimeline t(p, 10, 3);
  // 21 m climb and descent at 3 m/s, the rest at 10 m/s.
  EXPECT_NEAR(t.duration_s(), 2 * 21 / 3.0 + (p.length_m() - 42) / 10, 1e-9);
  EXPECT_NEAR(t.s_at(7), 21, 1e-9);  // top of the climb
  EXPECT_NEAR(t.s_at(3.5), 10.5, 1e-9);
  EXPECT_NEAR(t.s_at(8), 31, 1e-9);  // 1 s into the first leg
  EXPECT_EQ(t.s_at(-1), 0);
  EXPECT_EQ(t.s_at(1e9), p.length_m());
  EXPECT_THROW(PathTimeline(p, 0, 3), std::invalid_argument);
}

TEST(SplitArea, DronesShareTheScansWithoutOverlapOrGap) {
  const PathParams whole;
  const MissionPath all(whole);
  for (int n = 1; n <= 4; ++n) {
    std::vector<double> xs;
    for (int i = 0; i < n; ++i) {
      const MissionPath part(split_area(whole, n, i));
      xs.insert(xs.end(), part.scan_xs().begin(), part.scan_xs().end());
      EXPECT_EQ(part.at(0), Eigen::Vector3d(0, 0, 0));  // every drone from and back to HOME
      EXPECT_EQ(part.at(part.length_m()), Eigen::Vector3d(0, 0, 0));
    }
    EXPECT_EQ(xs, all.scan_xs()) << n;
  }
  EXPECT_EQ(MissionPath(split_area(whole, 11, 10)).scan_xs(), std::vector<double>{80});
  EXPECT_THROW(split_area(whole, 12, 0), std::invalid_argument);
  EXPECT_THROW(split_area(whole, 2, 2), std::invalid_argument);
}

}  // namespace
}  // namespace uavloc::sim
