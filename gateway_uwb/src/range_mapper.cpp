#include "uavloc/uwb/range_mapper.hpp"

#include <spdlog/spdlog.h>

namespace uavloc::uwb {

RangeMapper::RangeMapper(std::map<uint16_t, std::string> gd_by_address, int64_t latency_ns)
    : gd_by_address_(std::move(gd_by_address)), latency_ns_(latency_ns) {}

std::vector<MappedRange> RangeMapper::map(const Epoch& epoch, int64_t arrival_ns) {
  std::vector<MappedRange> out;
  out.reserve(epoch.ranges.size());
  for (const Range& r : epoch.ranges) {
    const auto it = gd_by_address_.find(r.address);
    if (it == gd_by_address_.end()) {
      ++unknown_;
      if (warned_.insert(r.address).second) {
        spdlog::warn("uwb: range from address 0x{:04X}, which is no GD of the station config; "
                     "ignoring it (counted in unknown_address)",
                     r.address);
      }
      continue;
    }
    MappedRange m;
    m.gd_id = it->second;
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
