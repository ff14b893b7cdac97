#pragma once
// Station config: protobuf text format (idl/config.proto), validated on load.
//
// Errors (syntax, unknown fields, bad values) throw ConfigError whose message names the file, the
// line and the field, e.g. "site.pbtxt:12:3: gd[2].uwb_address: duplicate address 0x1A02 (also GD1)".
#include <stdexcept>
#include <string>
#include <string_view>

#include "config.pb.h"

namespace uavloc::config {

using StationConfig = ::uavloc::config::StationConfig;

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Name used in messages for the embedded default.
inline constexpr std::string_view kEmbeddedName = "<embedded paper-testbed.pbtxt>";

// The embedded default: deploy/config/paper-testbed.pbtxt, compiled in.
std::string_view embedded_default_text();

// Parses and validates text; `origin` names the source in error messages.
StationConfig parse(std::string_view text, const std::string& origin);

// Loads `path`; an empty path means the embedded default.
StationConfig load(const std::string& path);

// Derived values with the documented defaults applied.
double gamma_d_m(const StationConfig& c);  // rolling accuracy (paper's table for h when unset)
double gamma_h_m(const StationConfig& c);  // altitude accuracy
double gd_height_m(const StationConfig& c, const GroundDevice& gd);

// The drone with that id, or nullptr.
const Drone* find_drone(const StationConfig& c, std::string_view id);

}  // namespace uavloc::config
