#pragma once
// Shared by the flight tests: the paper testbed's 10 GDs as the simulator's FlightGds.
#include <string>
#include <vector>

#include "uavloc/sim/flight.hpp"

namespace uavloc::sim::testing {

inline std::vector<FlightGd> paper_gds() {
  const double xy[10][2] = {{0, -26}, {30, -26}, {60, -26}, {-15, 0}, {15, 0},
                            {45, 0},  {75, 0},   {0, 26},   {30, 26}, {60, 26}};
  std::vector<FlightGd> g;
  for (int i = 0; i < 10; ++i) {
    g.push_back({"GD" + std::to_string(i + 1), static_cast<uint16_t>(0x1A01 + i), Eigen::Vector3d(xy[i][0], xy[i][1], 1)});
  }
  return g;
}

}  // namespace uavloc::sim::testing
