#pragma once
// The station config's `localizer` section (plus the error model and the GDs) as the localizer
// core's parameters. Shared by uavloc-localizer and the offline accuracy study
// (tests/bench/study_accuracy.cpp), so both run the localizer with exactly the same settings.
// Separate from uavloc_localization because it needs the runtime's config (protobuf).
#include <optional>
#include <string>
#include <vector>

#include "uavloc/localization/localizer.hpp"
#include "uavloc/runtime/config.hpp"

namespace uavloc::localization {

// What the command line can override.
struct ParamOverrides {
  std::vector<std::string> algorithms;     // empty: localizer.algorithms of the config, else all
  std::optional<double> range_latency_ms;  // unset: localizer.range_latency_ms
  double pending_timeout_s = 5;
  bool apply_time_offset = false;          // or localizer.apply_time_offset
  // Flight seconds per station second (a simulator run at --speed X): the drift model's time
  // constants are flight seconds, divided by this.
  double time_scale = 1;
};

// Throws std::invalid_argument for out-of-range values or an unknown algorithm name.
LocalizerParams params_from_config(const config::StationConfig& cfg, const ParamOverrides& o = {});

// Every GD of the config (id, antenna height) that `owns` accepts.
template <typename Owns>
std::vector<GroundDeviceInfo> ground_devices(const config::StationConfig& cfg, Owns owns) {
  std::vector<GroundDeviceInfo> gds;
  for (const auto& g : cfg.gd())
    if (owns(g.id())) gds.push_back({g.id(), config::gd_height_m(cfg, g)});
  return gds;
}

}  // namespace uavloc::localization
