// Fuzz harness: the TLV decoder on arbitrary bytes, fed whole and in chunks whose sizes come from
// the input itself. Invariants (abort on violation): both feedings decode the same responses;
// every published range passes the value checks; the buffer stays bounded.
#include <cstdint>
#include <cstdlib>
#include <string_view>
#include <vector>

#include "uavloc/uwb/tlv.hpp"

using namespace uavloc::uwb;

namespace {
struct Seen {
  uint8_t status;
  std::vector<Range> ranges;
  bool operator==(const Seen&) const = default;
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  ParseLimits limits;
  limits.max_distance_m = 100;
  const auto run = [&](bool chunked) {
    tlv::TlvDecoder d(limits);
    std::vector<Seen> seen;
    const auto on = [&](const tlv::Response& r) {
      for (const auto& rg : r.epoch.ranges) {
        if (!(rg.distance_m >= 0 && rg.distance_m <= limits.max_distance_m)) std::abort();
        if (!rg.quality || *rg.quality > 100) std::abort();
      }
      if (r.status != 0 && !r.epoch.ranges.empty()) std::abort();
      seen.push_back({r.status, r.epoch.ranges});
    };
    if (!chunked) {
      d.feed(in, on);
    } else {
      for (size_t p = 0; p < in.size();) {
        const size_t n = 1 + static_cast<uint8_t>(in[p]) % 7;
        d.feed(in.substr(p, n), on);
        p += n;
      }
    }
    if (d.pending_bytes() > tlv::kMaxResponseBytes) std::abort();
    d.flush_partial();
    return seen;
  };
  if (run(false) != run(true)) std::abort();
  return 0;
}
