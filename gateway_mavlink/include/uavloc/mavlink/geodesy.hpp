#pragma once
// Geodetic <-> local ENU about HOME, with GeographicLib's LocalCartesian (WGS84).
// Altitudes are treated as heights above the ellipsoid on both sides of every conversion; HOME's
// altitude is the reference, so z is metres above HOME's ground level.
#include <Eigen/Core>
#include <GeographicLib/LocalCartesian.hpp>

namespace uavloc::geo {

struct Geodetic {
  double lat_deg = 0;
  double lon_deg = 0;
  double alt_m = 0;
};

class EnuFrame {
 public:
  explicit EnuFrame(const Geodetic& home) : home_(home), lc_(home.lat_deg, home.lon_deg, home.alt_m) {}
  Eigen::Vector3d to_enu(const Geodetic& g) const {
    Eigen::Vector3d p;
    lc_.Forward(g.lat_deg, g.lon_deg, g.alt_m, p.x(), p.y(), p.z());
    return p;
  }
  Geodetic to_geodetic(const Eigen::Vector3d& p) const {
    Geodetic g;
    lc_.Reverse(p.x(), p.y(), p.z(), g.lat_deg, g.lon_deg, g.alt_m);
    return g;
  }
  const Geodetic& home() const { return home_; }

 private:
  Geodetic home_;
  GeographicLib::LocalCartesian lc_;
};

}  // namespace uavloc::geo
