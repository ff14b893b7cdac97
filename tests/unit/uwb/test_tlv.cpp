// The TLV decoder on hand-written frames (the layout of the DWM1001 Firmware API Guide and PANS shell output; docs/dwm1001.md, bytes typed
// out here, not produced by the code under test), across read boundaries, with garbage, cuts,
// error codes and impossible values; and the simulator's encoder checked against it.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "uavloc/uwb/tlv.hpp"
#include "uwb_tag.hpp"

namespace uavloc::uwb {
namespace {

using tlv::Response;
using tlv::TlvDecoder;

std::string hex(std::string_view h) {
  std::string out;
  unsigned v = 0;
  int n = 0;
  for (char c : h) {
    if (c == ' ') continue;
    v = v * 16 + static_cast<unsigned>(std::isdigit(static_cast<unsigned char>(c)) ? c - '0' : (c | 0x20) - 'a' + 10);
    if (++n == 2) {
      out.push_back(static_cast<char>(v));
      v = 0;
      n = 0;
    }
  }
  return out;
}

// dwm_loc_get answer: position (121, 50, 251) mm q 100 (the document's example), two anchors:
// 0x022E at 3440 mm q 95, 0x9280 at 5490 mm q 100; anchor positions (1000, -2000, 500) mm q 90.
const std::string kLoc2 = hex(
    "40 01 00"
    "41 0D 79 00 00 00 32 00 00 00 FB 00 00 00 64"
    "49 29 02"
    "2E 02 70 0D 00 00 5F E8 03 00 00 30 F8 FF FF F4 01 00 00 5A"
    "80 92 72 15 00 00 64 E8 03 00 00 30 F8 FF FF F4 01 00 00 5A");
const std::vector<Range> kLoc2Ranges = {{0x022E, 3.440, 95}, {0x9280, 5.490, 100}};
// No anchor in range.
const std::string kLoc0 = hex("40 01 00 41 0D 00 00 00 00 00 00 00 00 00 00 00 00 00 49 01 00");

struct Collected {
  std::vector<Response> responses;
  TlvDecoder::ResponseFn fn() {
    return [this](const Response& r) { responses.push_back(r); };
  }
};

TEST(TlvDecoder, DecodesALocGetResponse) {
  TlvDecoder d;
  Collected c;
  d.feed(kLoc2, c.fn());
  ASSERT_EQ(c.responses.size(), 1u);
  const auto& r = c.responses[0];
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.epoch.format, Format::kTlv);
  EXPECT_EQ(r.epoch.ranges, kLoc2Ranges);
  ASSERT_TRUE(r.epoch.position);
  EXPECT_EQ(*r.epoch.position, (TagPosition{0.121, 0.050, 0.251, 100}));
  EXPECT_EQ(r.rejected, 0u);
  EXPECT_EQ(d.pending_bytes(), 0u);
  for (size_t k = 0; k < kParseErrorCount; ++k) EXPECT_EQ(d.errors(static_cast<ParseError>(k)), 0u);
}

TEST(TlvDecoder, OneByteAtATimeAndEverySplitPoint) {
  const std::string stream = kLoc2 + kLoc0 + kLoc2;
  for (size_t split = 0; split <= stream.size(); ++split) {
    TlvDecoder d;
    Collected c;
    d.feed(std::string_view(stream).substr(0, split), c.fn());
    d.feed(std::string_view(stream).substr(split), c.fn());
    ASSERT_EQ(c.responses.size(), 3u) << split;
    EXPECT_EQ(c.responses[2].epoch.ranges, kLoc2Ranges);
  }
  TlvDecoder d;
  Collected c;
  for (char b : stream) d.feed(std::string_view(&b, 1), c.fn());
  ASSERT_EQ(c.responses.size(), 3u);
  EXPECT_EQ(c.responses[0].epoch.ranges, kLoc2Ranges);
  EXPECT_TRUE(c.responses[1].epoch.ranges.empty());
  EXPECT_EQ(c.responses[2].epoch.ranges, kLoc2Ranges);
  EXPECT_EQ(d.errors(ParseError::kNotARecord), 0u);
}

TEST(TlvDecoder, ErrorStatusesEndTheResponse) {
  TlvDecoder d;
  Collected c;
  d.feed(hex("40 01 04") + hex("40 01 01") + kLoc2 + hex("40 01 2A"), c.fn());
  ASSERT_EQ(c.responses.size(), 4u);
  EXPECT_EQ(c.responses[0].status, 4);  // busy
  EXPECT_EQ(c.responses[1].status, 1);
  EXPECT_TRUE(c.responses[1].epoch.ranges.empty());
  EXPECT_EQ(c.responses[2].epoch.ranges, kLoc2Ranges);
  EXPECT_EQ(c.responses[3].status, 0x2A);
  EXPECT_EQ(tlv::status_name(4), "busy");
  EXPECT_EQ(tlv::status_name(0x2A), "other");
}

TEST(TlvDecoder, GarbageBeforeAndBetweenIsSkippedAndCounted) {
  TlvDecoder d;
  Collected c;
  d.feed(std::string("\xFF\x00\x40\x02zz", 6) + kLoc2 + "DWM1001 TWR Real Time Location System\r\ndwm> " + kLoc0, c.fn());
  ASSERT_EQ(c.responses.size(), 2u);
  EXPECT_EQ(c.responses[0].epoch.ranges, kLoc2Ranges);
  EXPECT_EQ(d.errors(ParseError::kNotARecord), 2u);  // one per garbage run
}

TEST(TlvDecoder, ATruncatedResponseFollowedByAValidOne) {
  for (size_t cut : {4u, 10u, 19u, 22u, 40u, static_cast<unsigned>(kLoc2.size() - 5)}) {
    SCOPED_TRACE(cut);
    TlvDecoder d;
    Collected c;
    d.feed(kLoc2.substr(0, cut) + kLoc2, c.fn());
    ASSERT_GE(c.responses.size(), 1u);
    EXPECT_EQ(c.responses.back().epoch.ranges, kLoc2Ranges);
    EXPECT_EQ(d.pending_bytes(), 0u);
    EXPECT_GE(d.errors(ParseError::kTruncated) + d.errors(ParseError::kBadField) +
                  d.errors(ParseError::kBadCount),
              1u);
  }
  // A cut at the end of the stream: held until the caller's timeout flushes it.
  TlvDecoder d;
  Collected c;
  d.feed(kLoc2.substr(0, 30), c.fn());
  EXPECT_TRUE(c.responses.empty());
  EXPECT_EQ(d.pending_bytes(), 30u);
  EXPECT_TRUE(d.flush_partial());
  EXPECT_EQ(d.errors(ParseError::kTruncated), 1u);
  EXPECT_FALSE(d.flush_partial());
  d.feed(kLoc2, c.fn());
  EXPECT_EQ(c.responses.size(), 1u);
}

TEST(TlvDecoder, MalformedBlocksAreCountedByKind) {
  {
    TlvDecoder d;
    Collected c;
    // Anchor mode (48) instead of the tag's 49 block.
    d.feed(hex("40 01 00 41 0D 00 00 00 00 00 00 00 00 00 00 00 00 00 48 0E 01") + std::string(13, '\0') + kLoc0,
           c.fn());
    ASSERT_EQ(c.responses.size(), 1u);
    EXPECT_EQ(d.errors(ParseError::kBadField), 1u);
  }
  {
    TlvDecoder d;
    Collected c;
    // len disagrees with count; then count 15 > 14.
    d.feed(hex("40 01 00 41 0D 00 00 00 00 00 00 00 00 00 00 00 00 00 49 20 02") + kLoc0, c.fn());
    d.feed(hex("40 01 00 41 0D 00 00 00 00 00 00 00 00 00 00 00 00 00 49 2D 0F") + kLoc0, c.fn());
    ASSERT_EQ(c.responses.size(), 2u);
    EXPECT_EQ(d.errors(ParseError::kBadCount), 2u);
  }
  {
    TlvDecoder d;
    Collected c;
    d.feed(hex("40 01 00 42 0D") + kLoc0, c.fn());  // 41 0D missing
    ASSERT_EQ(c.responses.size(), 1u);
    EXPECT_EQ(d.errors(ParseError::kBadField), 1u);
  }
}

TEST(TlvDecoder, ImpossibleValuesAreRejected) {
  // 4 anchors: 200 m (beyond 100 m), 0xFFFFFF00 mm (a negative int32), quality 101, and 0 m valid.
  const std::string r = hex(
      "40 01 00 41 0D 00 00 00 00 00 00 00 00 00 00 00 00 65"  // position quality 101: dropped
      "49 51 04"
      "01 1A 40 0D 03 00 64 00 00 00 00 00 00 00 00 00 00 00 00 00"
      "02 1A 00 FF FF FF 64 00 00 00 00 00 00 00 00 00 00 00 00 00"
      "03 1A E8 03 00 00 65 00 00 00 00 00 00 00 00 00 00 00 00 00"
      "04 1A 00 00 00 00 32 00 00 00 00 00 00 00 00 00 00 00 00 00");
  ParseLimits lim;
  lim.max_distance_m = 100;
  TlvDecoder d(lim);
  Collected c;
  d.feed(r, c.fn());
  ASSERT_EQ(c.responses.size(), 1u);
  EXPECT_EQ(c.responses[0].rejected, 3u);
  EXPECT_EQ(c.responses[0].epoch.ranges, (std::vector<Range>{{0x1A04, 0.0, 50}}));
  EXPECT_FALSE(c.responses[0].epoch.position);
  lim.max_distance_m = 250;  // the 200 m one is fine under a larger limit
  TlvDecoder d2(lim);
  Collected c2;
  d2.feed(r, c2.fn());
  EXPECT_EQ(c2.responses[0].rejected, 2u);
}

TEST(TlvDecoder, RandomGarbageAndRandomChunksKeepEveryValidResponse) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    std::mt19937 rng(seed);
    std::string stream;
    int valid = 0;
    for (int k = 0; k < 300; ++k) {
      const int g = static_cast<int>(rng() % 60);
      for (int i = 0; i < g; ++i) {
        char b = static_cast<char>(rng());
        if (b == '\x40') b = '\x41';  // keep garbage from forming response starts by chance
        stream.push_back(b);
      }
      stream += (k % 3 == 0) ? kLoc0 : kLoc2;
      ++valid;
    }
    TlvDecoder d;
    Collected c;
    for (size_t p = 0; p < stream.size();) {
      const size_t n = 1 + rng() % 50;
      d.feed(std::string_view(stream).substr(p, n), c.fn());
      p += n;
    }
    EXPECT_EQ(static_cast<int>(c.responses.size()), valid) << seed;
    EXPECT_GT(d.errors(ParseError::kNotARecord), 0u);
  }
}

TEST(TlvDecoder, PureRandomBytesNeverYieldARangeAndStayBounded) {
  std::mt19937 rng(77);
  TlvDecoder d;
  size_t ranges = 0;
  for (int k = 0; k < 2000; ++k) {
    std::string chunk;
    for (int i = 0; i < 100; ++i) chunk.push_back(static_cast<char>(rng()));
    d.feed(chunk, [&](const Response& r) { ranges += r.epoch.ranges.size(); });
    ASSERT_LE(d.pending_bytes(), tlv::kMaxResponseBytes);
  }
  EXPECT_EQ(ranges, 0u);
}

TEST(TlvDecoder, ReadsWhatTheSimulatedTagWrites) {
  TlvDecoder d;
  Collected c;
  d.feed(sim::format_loc_get({{0x1A01, 3.4567}, {0x1A02, 12.0}, {0x1A03, 0.0}, {0x1A04, 59.9994}, {0x1A05, 1}}),
         c.fn());
  ASSERT_EQ(c.responses.size(), 1u);
  EXPECT_EQ(c.responses[0].epoch.ranges,
            (std::vector<Range>{{0x1A01, 3.457, 100}, {0x1A02, 12.0, 100}, {0x1A03, 0.0, 100}, {0x1A04, 59.999, 100}}));
}

}  // namespace
}  // namespace uavloc::uwb
