#pragma once
// The simulator's own air-to-ground link physics, written from the paper's section "A2G links and
// ground error" (no localizer code: the simulator is the ground truth the localizer's model is
// tested against, so it must not share it).
//
// P(LoS) (los_probability): the paper's Table "line of sight probabilities" (after Al-Hourani et
// al. 2014), linear in the elevation angle between its rows (20, 26.5, 45, 60, 80 deg; 100 % above
// 80 deg). Below 20 deg the paper only says links "could be mixed": there the table's 20-deg value
// is continued with Al-Hourani's sigmoid P(a) = 1 / (1 + A exp(-B (a - A))) scaled to be
// continuous at 20 deg ((A, B) = (4.88, 0.43), (9.61, 0.16), (12.08, 0.11), (27.23, 0.08) for
// sub-urban, urban, dense, high-rise), each class capped by the less crowded one (the sigmoids
// would cross near 0 deg). OPEN: always LoS (an obstacle-free field).
namespace uavloc::sim {

// In the order of the station config's Simulation.Environment.
enum class Environment { kOpen, kSuburban, kUrban, kDense, kHighrise };

double los_probability(double elevation_deg, Environment env);

}  // namespace uavloc::sim
