#pragma once
// The station config's mission and simulation settings as the simulator's and the planner's plain
// structs, with the paper's defaults for the flown altitude h (so the simulated and the planned
// path come from the same code).
#include <string>

#include "uavloc/runtime/config.hpp"
#include "uavloc/sim/sim_settings.hpp"

namespace uavloc::sim {

// altitude_m > 0 overrides mission.altitude_m (and with it the default gammas).
SimSettings settings_from_config(const config::StationConfig& cfg, double altitude_m = 0);

// Throws std::invalid_argument when a simulation setting is out of its range (settings_from_config
// calls it; call it again after command-line overrides).
void validate(const SimSettings& s);

NoiseMode parse_noise_mode(const std::string& s);        // paper | white | none | random-walk | steps | mixture
Environment parse_environment(const std::string& s);     // open | sub-urban | urban | dense | high-rise
const char* to_string(NoiseMode m);
const char* to_string(Environment e);

}  // namespace uavloc::sim
