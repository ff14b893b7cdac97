#pragma once
// Test data: the paper's scan pattern (vertical scans joined by horizontal legs, a waypoint every
// metre at constant altitude) and exact or noisy measurements of a GD from it.
#include <Eigen/Core>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "uavloc/localization/types.hpp"

namespace uavloc::localization::testing {

struct ScanPlan {
  double x_min_m = -20, x_max_m = 80, y_min_m = -50, y_max_m = 50;
  double spacing_m = 10;   // between vertical scans
  double step_m = 1;       // Iw
  double z_m = 21;         // h0 + h
};

// Waypoints along the boustrophedon: up the first scan, across, down the next, ...
inline std::vector<Eigen::Vector3d> scan_waypoints(const ScanPlan& p = {}) {
  std::vector<Eigen::Vector3d> w;
  bool up = true;
  for (double x = p.x_min_m; x <= p.x_max_m + 1e-9; x += p.spacing_m) {
    const double y0 = up ? p.y_min_m : p.y_max_m, dir = up ? 1 : -1;
    const int n = static_cast<int>(std::lround((p.y_max_m - p.y_min_m) / p.step_m));
    for (int i = 0; i <= n; ++i) w.emplace_back(x, y0 + dir * i * p.step_m, p.z_m);
    // Horizontal leg to the next scan (its end point starts the next scan).
    if (x + p.spacing_m <= p.x_max_m + 1e-9) {
      const int m = static_cast<int>(std::lround(p.spacing_m / p.step_m));
      const double y_leg = up ? p.y_max_m : p.y_min_m;
      for (int i = 1; i < m; ++i) w.emplace_back(x + i * p.step_m, y_leg, p.z_m);
    }
    up = !up;
  }
  return w;
}

inline Measurement measurement_of(const Eigen::Vector3d& waypoint, const Eigen::Vector3d& gd,
                                  double slant_m, const std::string& gd_id = "GD") {
  Measurement m;
  m.gd_id = gd_id;
  m.drone_id = "drone1";
  m.waypoint_m = waypoint;
  m.slant_m = slant_m;
  m.ground_m = ground_distance_m(slant_m, waypoint.z(), gd.z());
  return m;
}

// Measurements of `gd` from every waypoint within `max_ground_m`, slant noise N(0, sigma) when
// sigma > 0 (seeded: reproducible).
inline std::vector<Measurement> measure(const std::vector<Eigen::Vector3d>& waypoints,
                                        const Eigen::Vector3d& gd, double max_ground_m = 60,
                                        double sigma_m = 0, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, sigma_m > 0 ? sigma_m : 1);
  std::vector<Measurement> ms;
  for (const auto& w : waypoints) {
    if ((w.head<2>() - gd.head<2>()).norm() > max_ground_m) continue;
    double s = (w - gd).norm();
    if (sigma_m > 0) s += noise(rng);
    ms.push_back(measurement_of(w, gd, s));
    // One waypoint per 0.1 s of flight (10 m/s, Iw = 1 m): stamps order them along the path.
    ms.back().stamp_ns = static_cast<int64_t>(&w - waypoints.data()) * 100'000'000;
  }
  return ms;
}

// The paper's ten GDs (antennas at 1 m).
inline std::vector<Eigen::Vector3d> paper_gds() {
  return {{0, -26, 1}, {30, -26, 1}, {60, -26, 1}, {-15, 0, 1}, {15, 0, 1},
          {45, 0, 1},  {75, 0, 1},   {0, 26, 1},   {30, 26, 1}, {60, 26, 1}};
}

}  // namespace uavloc::localization::testing
