#include <gtest/gtest.h>

#include <cmath>

#include "fixture.hpp"
#include "uavloc/dashboard/svg.hpp"

namespace uavloc::dashboard {
namespace {

TEST(Ellipse95, AxisAlignedAndRotated) {
  Ellipse e{};
  ASSERT_TRUE(ellipse_95(4, 0, 1, e));
  EXPECT_NEAR(e.rx_m, std::sqrt(kChi2_95_2dof * 4), 1e-12);
  EXPECT_NEAR(e.ry_m, std::sqrt(kChi2_95_2dof * 1), 1e-12);
  EXPECT_NEAR(e.angle_deg, 0, 1e-12);
  // Variance 3 along the diagonal x = y, 1 across it: C = R diag(3, 1) R^T, R rotation by 45 deg.
  ASSERT_TRUE(ellipse_95(2, 1, 2, e));
  EXPECT_NEAR(e.rx_m, std::sqrt(kChi2_95_2dof * 3), 1e-12);
  EXPECT_NEAR(e.ry_m, std::sqrt(kChi2_95_2dof * 1), 1e-12);
  EXPECT_NEAR(e.angle_deg, 45, 1e-12);
  EXPECT_FALSE(ellipse_95(1, 2, 1, e));  // not positive semi-definite
  EXPECT_FALSE(ellipse_95(kNaN, 0, 1, e));
  EXPECT_FALSE(ellipse_95(0, 0, 0, e));
}

TEST(Svg, HostileTextIsEscaped) {
  Snapshot s = test::fixed_snapshot();
  s.mission.mission_id = "a<b>&\"c\"\x01\xff";
  finalize(s);
  const std::string svg = render_svg(s, "lsq");
  EXPECT_NE(svg.find("a&lt;b&gt;&amp;&quot;c&quot;??"), std::string::npos);
  EXPECT_EQ(svg.find('\x01'), std::string::npos);
}

TEST(Svg, EllipseOnlyForRobustWithCovariance) {
  const std::string svg = render_svg(test::finalized(test::fixed_snapshot()), "lsq");
  size_t ellipses = 0;
  for (size_t at = svg.find("<ellipse"); at != std::string::npos; at = svg.find("<ellipse", at + 1)) {
    ++ellipses;
  }
  EXPECT_EQ(ellipses, 2u);  // GD1's robust estimate and the legend's sample
}

TEST(GoldenSvg, FixedSnapshot) {
  test::expect_golden(render_svg(test::finalized(test::fixed_snapshot()), "lsq"), "map.svg");
}

}  // namespace
}  // namespace uavloc::dashboard
