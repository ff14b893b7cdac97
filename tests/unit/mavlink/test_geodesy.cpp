// ENU about HOME against GeographicLib's own geodesic solution (an independent computation).
#include <GeographicLib/Geodesic.hpp>
#include <gtest/gtest.h>

#include "uavloc/mavlink/geodesy.hpp"

namespace uavloc::geo {
namespace {

const Geodetic kHome{43.1107, 12.3892, 300.0};

TEST(Geodesy, RoundTripIsExact) {
  const EnuFrame f(kHome);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(80, -50, 21), Eigen::Vector3d(-20, 50, 1),
                                  Eigen::Vector3d(1234.5, -987.6, 120)}) {
    const Eigen::Vector3d back = f.to_enu(f.to_geodetic(p));
    EXPECT_NEAR((back - p).norm(), 0, 1e-6) << p.transpose();
  }
}

TEST(Geodesy, HorizontalOffsetsMatchTheGeodesic) {
  const EnuFrame f(kHome);
  const auto& g = GeographicLib::Geodesic::WGS84();
  // Points at known distance and azimuth from HOME, by the direct geodesic problem.
  for (double azi : {0.0, 45.0, 90.0, 200.0}) {
    for (double dist : {10.0, 100.0, 500.0}) {
      double lat = 0, lon = 0;
      g.Direct(kHome.lat_deg, kHome.lon_deg, azi, dist, lat, lon);
      const Eigen::Vector3d p = f.to_enu(Geodetic{lat, lon, kHome.alt_m});
      const double a = azi * M_PI / 180;
      // The geodesic runs on the ellipsoid; HOME is alt_m above it, where the same angle spans
      // (R + alt) / R times the distance. Over a few hundred metres the tangent plane and the
      // geodesic then agree to millimetres in the horizontal; z drops by the curvature, d^2 / (2 R).
      const double scale = 1 + kHome.alt_m / 6.371e6;
      EXPECT_NEAR(p.x(), scale * dist * std::sin(a), 1e-3 + dist * 2e-6) << azi << " " << dist;
      EXPECT_NEAR(p.y(), scale * dist * std::cos(a), 1e-3 + dist * 2e-6) << azi << " " << dist;
      EXPECT_NEAR(p.z(), -dist * dist / (2 * 6.371e6), 1e-3);
    }
  }
}

TEST(Geodesy, OneMicrodegreeOfLatitudeIsAbout11cm) {
  // MAVLink's 1e-7 degree resolution is ~1 cm: the ENU conversion must not lose it.
  const EnuFrame f(kHome);
  const Eigen::Vector3d p = f.to_enu(Geodetic{kHome.lat_deg + 1e-6, kHome.lon_deg, kHome.alt_m});
  EXPECT_NEAR(p.y(), 0.1112, 0.0005);
  EXPECT_NEAR(p.x(), 0, 1e-9);
}

}  // namespace
}  // namespace uavloc::geo
