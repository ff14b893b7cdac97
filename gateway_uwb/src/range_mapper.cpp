#include "uavloc/uwb/range_mapper.hpp"

#include <spdlog/spdlog.h>

#include <cstdio>

namespace uavloc::uwb {

RangeMapper::RangeMapper(std::map<uint16_t, std::string> gd_by_address, int64_t latency_ns,
                         bool allow_unknown)
    : gd_by_address_(std::move(gd_by_address)), latency_ns_(latency_ns), allow_unknown_(allow_unknown) {}

std::string RangeMapper::unknown_gd_id(uint16_t address) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "uwb-%04X", static_cast<unsigned>(address));
  return buf;
}

std::vector<MappedRange> RangeMapper::map(const Epoch& epoch, int64_t arrival_ns) {
  std::vector<MappedRange> out;
  out.reserve(epoch.ranges.size());
  for (const Range& r : epoch.ranges) {
    const auto it = gd_by_address_.find(r.address);
    const bool known = it != gd_by_address_.end();
    if (!known) {
      ++unknown_;
      if (warned_.insert(r.address).second) {
        if (allow_unknown_) {
          spdlog::warn("uwb: range from address 0x{:04X}, which is no GD of the station config; "
                       "publishing it as GD '{}' (unknown GDs allowed; counted in unknown_address)",
                       r.address, unknown_gd_id(r.address));
        } else {
          spdlog::warn("uwb: range from address 0x{:04X}, which is no GD of the station config; "
                       "ignoring it (counted in unknown_address)",
                       r.address);
        }
      }
      if (!allow_unknown_) continue;
    }
    MappedRange m;
    m.gd_id = known ? it->second : unknown_gd_id(r.address);
    m.stamp_ns = arrival_ns - latency_ns_;
    m.slant_m = r.distance_m;
    m.quality = r.quality.value_or(100);
    m.seq = next_seq_++;
    m.uwb_address = r.address;
    m.source = to_string(epoch.format);
    out.push_back(std::move(m));
    ++mapped_;
  }
  return out;
}

}  // namespace uavloc::uwb
