#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "uavloc/uwb/line_assembler.hpp"

namespace uavloc::uwb {
namespace {

std::vector<std::string> feed_all(LineAssembler& a, std::string_view bytes, size_t chunk) {
  std::vector<std::string> lines;
  for (size_t p = 0; p < bytes.size(); p += chunk) {
    a.feed(bytes.substr(p, chunk), [&](std::string_view l) { lines.emplace_back(l); });
  }
  return lines;
}

constexpr std::string_view kStream =
    "DWM1001 TWR Real Time Location System\r\n\r\ndwm> lec\r\n"
    "dwm> DIST,1,AN0,022E,7.94,8.03,0.00,3.44\r\n"
    "DIST,1,AN0,022E,7.94,8.03,0.00,3.45\r\n"
    "dwm> dwm> \r\n"
    "partial";

const std::vector<std::string> kExpected = {
    "DWM1001 TWR Real Time Location System", "", "lec",
    "DIST,1,AN0,022E,7.94,8.03,0.00,3.44", "DIST,1,AN0,022E,7.94,8.03,0.00,3.45", ""};

TEST(LineAssembler, SplitsStripsCrAndDropsPrompts) {
  LineAssembler a;
  EXPECT_EQ(feed_all(a, kStream, kStream.size()), kExpected);
  EXPECT_EQ(a.partial(), "partial");
  EXPECT_EQ(a.overlong(), 0u);
}

TEST(LineAssembler, ChunkSizeDoesNotMatter) {
  for (size_t chunk : {1, 2, 3, 7, 64}) {
    LineAssembler a;
    EXPECT_EQ(feed_all(a, kStream, chunk), kExpected) << "chunk " << chunk;
    EXPECT_EQ(a.partial(), "partial");
  }
}

TEST(LineAssembler, PromptOnlyInsideALineIsKept) {
  LineAssembler a;
  EXPECT_EQ(feed_all(a, "x dwm> y\n", 1), std::vector<std::string>{"x dwm> y"});
}

TEST(LineAssembler, OverlongLinesAreDiscardedAndCounted) {
  LineAssembler a(16);
  const std::string garbage(100, 'x');
  const std::string input = garbage + "\nshort\n" + garbage + garbage + "\r\nok\n";
  EXPECT_EQ(feed_all(a, input, 1), (std::vector<std::string>{"short", "ok"}));
  EXPECT_EQ(a.overlong(), 2u);
  // Exactly at the cap is still a line.
  LineAssembler b(5);
  EXPECT_EQ(feed_all(b, "12345\n123456\n", 1), std::vector<std::string>{"12345"});
  EXPECT_EQ(b.overlong(), 1u);
}

TEST(LineAssembler, ResetDropsThePartialLine) {
  LineAssembler a;
  a.feed("half", [](std::string_view) {});
  a.reset();
  EXPECT_EQ(feed_all(a, "whole\n", 1), std::vector<std::string>{"whole"});
}

TEST(StripPrompt, RemovesLeadingPrompts) {
  EXPECT_EQ(strip_prompt("dwm> dwm> POS,1,2,3,4"), "POS,1,2,3,4");
  EXPECT_EQ(strip_prompt("dwm>"), "");
  EXPECT_EQ(strip_prompt("dwm"), "dwm");
}

}  // namespace
}  // namespace uavloc::uwb
