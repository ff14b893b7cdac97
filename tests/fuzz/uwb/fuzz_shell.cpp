// Fuzz harness: the shell side -- line assembly (whole and in input-driven chunks) and every line
// parser (lec, les, lep, lines). Invariants (abort on violation): both feedings yield the same
// lines; a parser never returns a range that fails the value checks or more anchors than the
// record limit; a result without a record holds no range.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "uavloc/uwb/line_assembler.hpp"
#include "uavloc/uwb/parsers.hpp"

using namespace uavloc::uwb;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  ParseLimits limits;
  limits.max_distance_m = 100;
  const auto lines_of = [&](bool chunked) {
    LineAssembler a(256);
    std::vector<std::string> out;
    const auto on = [&](std::string_view l) { out.emplace_back(l); };
    if (!chunked) {
      a.feed(in, on);
    } else {
      for (size_t p = 0; p < in.size();) {
        const size_t n = 1 + static_cast<uint8_t>(in[p]) % 5;
        a.feed(in.substr(p, n), on);
        p += n;
      }
    }
    return out;
  };
  const auto lines = lines_of(false);
  if (lines != lines_of(true)) std::abort();
  // The raw input as one line too: the parsers must cope with any bytes, '\n' and '\r' included.
  std::vector<std::string_view> all(lines.begin(), lines.end());
  all.push_back(in);
  for (const auto line : all) {
    for (Format f : {Format::kLec, Format::kLes, Format::kLep, Format::kLines}) {
      const LineResult r = parse_line(f, line, limits);
      if (!r.record && !r.epoch.ranges.empty()) std::abort();
      if (r.epoch.ranges.size() > kMaxAnchorsPerRecord && f != Format::kLes) std::abort();
      for (const auto& rg : r.epoch.ranges) {
        if (!(rg.distance_m >= 0 && rg.distance_m <= limits.max_distance_m)) std::abort();
      }
      if (r.epoch.position && !(std::isfinite(r.epoch.position->x_m) && r.epoch.position->quality <= 100)) {
        std::abort();
      }
    }
  }
  return 0;
}
