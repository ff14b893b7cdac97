#pragma once
// Maps parsed ranges to the samples the gateway publishes: UWB short address -> GD id (from the
// station config's gd list), stamp = arrival time minus the configured UWB pipeline latency,
// quality 100 when the format carries none, a sequence number that counts every mapped sample.
// Ranges from addresses not in the list are counted (and logged once per address); they are mapped
// only when unknown GDs are allowed, with gd_id "uwb-<4 uppercase hex digits>" (e.g. "uwb-1A0B").
// Not thread-safe except the counters, which may be read from any thread.
#include <atomic>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "uavloc/uwb/parsers.hpp"

namespace uavloc::uwb {

struct MappedRange {
  std::string gd_id;
  int64_t stamp_ns = 0;
  double slant_m = 0;
  uint8_t quality = 100;
  uint32_t seq = 0;
  uint16_t uwb_address = 0;
  std::string_view source;  // to_string(Format): static storage
};

class RangeMapper {
 public:
  RangeMapper(std::map<uint16_t, std::string> gd_by_address, int64_t latency_ns,
              bool allow_unknown = false);
  static std::string unknown_gd_id(uint16_t address);

  std::vector<MappedRange> map(const Epoch& epoch, int64_t arrival_ns);

  uint64_t unknown_addresses() const { return unknown_.load(); }
  uint64_t mapped() const { return mapped_.load(); }

 private:
  std::map<uint16_t, std::string> gd_by_address_;
  int64_t latency_ns_;
  bool allow_unknown_;
  uint32_t next_seq_ = 0;
  std::set<uint16_t> warned_;
  std::atomic<uint64_t> unknown_{0};
  std::atomic<uint64_t> mapped_{0};
};

}  // namespace uavloc::uwb
