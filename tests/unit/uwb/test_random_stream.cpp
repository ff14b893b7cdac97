// Robustness: a seeded random byte stream mixed with valid lec lines, assembled in random chunk
// sizes. Every valid line that follows garbage must still come out intact.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "uavloc/uwb/line_assembler.hpp"
#include "uavloc/uwb/parsers.hpp"

namespace uavloc::uwb {
namespace {

struct Expected {
  std::vector<Range> ranges;
};

std::string lec_line(const std::vector<Range>& ranges) {
  std::string s = "DIST," + std::to_string(ranges.size());
  char buf[80];
  for (size_t i = 0; i < ranges.size(); ++i) {
    std::snprintf(buf, sizeof buf, ",AN%zu,%04X,1.00,-2.00,0.50,%.2f", i,
                  static_cast<unsigned>(ranges[i].address), ranges[i].distance_m);
    s += buf;
  }
  return s + "\r\n";
}

void run_stream(uint32_t seed, bool one_byte_at_a_time) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> garbage_len(0, 200);
  std::uniform_int_distribution<int> anchors(0, 4);
  std::uniform_int_distribution<int> centimetres(0, 9999);
  std::uniform_int_distribution<int> address(0, 0xFFFF);
  std::uniform_int_distribution<int> chunk(1, 97);

  std::string stream;
  std::vector<std::vector<Range>> expected;
  for (int round = 0; round < 300; ++round) {
    const int g = garbage_len(rng);
    for (int k = 0; k < g; ++k) stream.push_back(static_cast<char>(byte(rng)));
    std::vector<Range> rs;
    const int n = anchors(rng);
    for (int a = 0; a < n; ++a) {
      rs.push_back(Range{static_cast<uint16_t>(address(rng)), centimetres(rng) / 100.0, {}});
    }
    stream += lec_line(rs);
    expected.push_back(rs);
  }

  LineAssembler assembler;
  std::vector<std::vector<Range>> got;
  uint64_t errors = 0;
  const auto on_line = [&](std::string_view line) {
    const auto r = parse_lec(line);
    for (auto e : r.errors) errors += e;
    // The valid lines are exactly the records without a truncation / count / field problem.
    if (r.record && r.error_count(ParseError::kTruncated) == 0 &&
        r.error_count(ParseError::kBadCount) == 0 && r.error_count(ParseError::kBadField) == 0 &&
        r.error_count(ParseError::kBadNumber) == 0 && r.error_count(ParseError::kBadAddress) == 0) {
      got.push_back(r.epoch.ranges);
    }
  };
  for (size_t p = 0; p < stream.size();) {
    const size_t n = one_byte_at_a_time ? 1 : static_cast<size_t>(chunk(rng));
    assembler.feed(std::string_view(stream).substr(p, n), on_line);
    p += n;
  }

  // Garbage may by chance contain a record start; the valid lines must appear in order in `got`.
  size_t k = 0;
  for (const auto& g : got) {
    if (k < expected.size() && g == expected[k]) ++k;
  }
  EXPECT_EQ(k, expected.size()) << "seed " << seed;
  EXPECT_GT(errors, 0u) << "the garbage produced no parse error at all";
}

TEST(RandomStream, ValidLinesSurviveGarbageInRandomChunks) {
  for (uint32_t seed : {1u, 2u, 3u, 20240601u}) run_stream(seed, false);
}

TEST(RandomStream, ValidLinesSurviveGarbageOneByteAtATime) { run_stream(7u, true); }

TEST(RandomStream, PureGarbageNeverYieldsARange) {
  std::mt19937 rng(99);
  std::uniform_int_distribution<int> byte(0, 255);
  LineAssembler assembler(256);
  size_t ranges = 0;
  std::string chunk;
  for (int i = 0; i < 200000; ++i) chunk.push_back(static_cast<char>(byte(rng)));
  for (Format f : {Format::kLec, Format::kLes, Format::kLep, Format::kLines}) {
    assembler.feed(chunk, [&](std::string_view line) { ranges += parse_line(f, line).epoch.ranges.size(); });
  }
  // Random bytes essentially never form "DIST,<n>,AN0,<hex>,..." or "<hex>,<number>".
  EXPECT_EQ(ranges, 0u);
  EXPECT_GT(assembler.overlong(), 0u);
}

}  // namespace
}  // namespace uavloc::uwb
