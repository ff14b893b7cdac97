// Parsers on the exact example lines of the DWM1001 Firmware API Guide and PANS shell output; docs/dwm1001.md, and on broken variants.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "uavloc/uwb/parsers.hpp"

namespace uavloc::uwb {
namespace {

// The example lines of dwm1001-formats.md, verbatim.
constexpr std::string_view kLec =
    "DIST,4,AN0,022E,7.94,8.03,0.00,3.44,AN1,9280,7.95,0.00,0.00,5.49,AN2,DCAE,0.00,8.03,0.00,7.73,"
    "AN3,5431,0.00,0.00,0.00,8.73,POS,6.95,5.37,-1.97,52";
constexpr std::string_view kLes =
    "022E[7.94,8.03,0.00]=3.38 9280[7.95,0.00,0.00]=5.49 DCAE[0.00,8.03,0.00]=7.73 "
    "5431[0.00,0.00,0.00]=9.01 le_us=3082 est[6.97,5.17,-1.77,53]";
constexpr std::string_view kLep = "POS,7.10,5.24,-2.03,53";

using Ranges = std::vector<Range>;

const Ranges kLecRanges = {{0x022E, 3.44, {}}, {0x9280, 5.49, {}}, {0xDCAE, 7.73, {}}, {0x5431, 8.73, {}}};
const Ranges kLesRanges = {{0x022E, 3.38, {}}, {0x9280, 5.49, {}}, {0xDCAE, 7.73, {}}, {0x5431, 9.01, {}}};

// Only the listed error kinds (with their counts) are set.
void expect_errors(const LineResult& r, std::initializer_list<std::pair<ParseError, uint32_t>> want) {
  for (size_t k = 0; k < kParseErrorCount; ++k) {
    const auto e = static_cast<ParseError>(k);
    uint32_t expected = 0;
    for (const auto& [kind, n] : want) {
      if (kind == e) expected = n;
    }
    EXPECT_EQ(r.error_count(e), expected) << to_string(e);
  }
}

TEST(ParseLec, DocumentExample) {
  const auto r = parse_lec(kLec);
  EXPECT_TRUE(r.ok());
  EXPECT_TRUE(r.record);
  EXPECT_EQ(r.epoch.format, Format::kLec);
  EXPECT_EQ(r.epoch.ranges, kLecRanges);
  ASSERT_TRUE(r.epoch.position);
  EXPECT_EQ(*r.epoch.position, (TagPosition{6.95, 5.37, -1.97, 52}));
  EXPECT_EQ(r.rejected, 0u);
}

TEST(ParseLec, WithoutPositionAndWithCarriageReturnAndSpaces) {
  const auto r = parse_lec("  DIST,2,AN0,1a01,0.00,0.00,0.00,12.50,AN1,1A02,0.00,0.00,0.00,3.00\r");
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.epoch.ranges, (Ranges{{0x1A01, 12.5, {}}, {0x1A02, 3.0, {}}}));
  EXPECT_FALSE(r.epoch.position);
}

TEST(ParseLec, ZeroAnchors) {
  const auto r = parse_lec("DIST,0");
  EXPECT_TRUE(r.ok());
  EXPECT_TRUE(r.record);
  EXPECT_TRUE(r.epoch.ranges.empty());
  const auto p = parse_lec("DIST,0,POS,1.00,2.00,3.00,40");
  EXPECT_TRUE(p.ok());
  EXPECT_EQ(*p.epoch.position, (TagPosition{1, 2, 3, 40}));
}

TEST(ParseLec, GluedLineResynchronisesOnTheLastStart) {
  // A line cut short, the next starting in the middle of it.
  const std::string glued = "DIST,4,AN0,022E,7.94,8.03,0.00,3.44,AN1,9280,7.9" + std::string(kLec);
  const auto r = parse_lec(glued);
  expect_errors(r, {{ParseError::kGlued, 1}});
  EXPECT_EQ(r.epoch.ranges, kLecRanges);
  EXPECT_TRUE(r.epoch.position);

  // Three records on one line: two fragments dropped.
  const std::string three = "DIST,4,AN0,022E,7.DIST,4,AN0,02" + std::string(kLec);
  const auto t = parse_lec(three);
  expect_errors(t, {{ParseError::kGlued, 2}});
  EXPECT_EQ(t.epoch.ranges, kLecRanges);

  // The tail of a record (no start of its own) before a complete one.
  const auto tail = parse_lec("0.00,8.73,POS,6.95,5.37,-1.97,52" + std::string(kLec));
  expect_errors(tail, {{ParseError::kGlued, 1}});
  EXPECT_EQ(tail.epoch.ranges, kLecRanges);
}

TEST(ParseLec, TruncatedKeepsOnlyProvablyCompleteAnchors) {
  // Cut inside AN2: AN0 and AN1 are followed by a separator, kept.
  auto r = parse_lec("DIST,4,AN0,022E,7.94,8.03,0.00,3.44,AN1,9280,7.95,0.00,0.00,5.49,AN2,DC");
  expect_errors(r, {{ParseError::kTruncated, 1}});
  EXPECT_EQ(r.epoch.ranges, (Ranges{kLecRanges[0], kLecRanges[1]}));
  EXPECT_TRUE(r.record);

  // Cut right after AN1's distance: it may itself be cut ("5.4" of "5.49"), rejected.
  r = parse_lec("DIST,4,AN0,022E,7.94,8.03,0.00,3.44,AN1,9280,7.95,0.00,0.00,5.4");
  expect_errors(r, {{ParseError::kTruncated, 1}});
  EXPECT_EQ(r.epoch.ranges, (Ranges{kLecRanges[0]}));

  // Cut inside a label.
  r = parse_lec("DIST,4,AN0,022E,7.94,8.03,0.00,3.44,A");
  expect_errors(r, {{ParseError::kTruncated, 1}});
  EXPECT_EQ(r.epoch.ranges, (Ranges{kLecRanges[0]}));

  // Cut inside POS: the ranges are complete, the position is dropped.
  r = parse_lec(kLec.substr(0, kLec.size() - 8));
  expect_errors(r, {{ParseError::kTruncated, 1}});
  EXPECT_EQ(r.epoch.ranges, kLecRanges);
  EXPECT_FALSE(r.epoch.position);

  for (std::string_view cut : {"DIST", "DIST,", "DIST,4", "DIST,4,"}) {
    const auto c = parse_lec(cut);
    EXPECT_FALSE(c.ok()) << cut;
    EXPECT_TRUE(c.epoch.ranges.empty()) << cut;
  }
  EXPECT_EQ(parse_lec("DIST,4,").error_count(ParseError::kTruncated), 1u);
}

TEST(ParseLec, CountMismatch) {
  // Fewer anchors than announced, then POS: complete anchors kept.
  auto r = parse_lec("DIST,3,AN0,022E,7.94,8.03,0.00,3.44,AN1,9280,7.95,0.00,0.00,5.49,POS,1,2,3,50");
  expect_errors(r, {{ParseError::kBadCount, 1}});
  EXPECT_EQ(r.epoch.ranges, (Ranges{kLecRanges[0], kLecRanges[1]}));
  EXPECT_TRUE(r.epoch.position);

  // More anchors than announced: the announced ones kept.
  r = parse_lec("DIST,1,AN0,022E,7.94,8.03,0.00,3.44,AN1,9280,7.95,0.00,0.00,5.49");
  expect_errors(r, {{ParseError::kBadCount, 1}});
  EXPECT_EQ(r.epoch.ranges, (Ranges{kLecRanges[0]}));

  for (std::string_view bad : {"DIST,x,AN0", "DIST,-1,AN0", "DIST,15,AN0", "DIST,4.0,AN0"}) {
    const auto b = parse_lec(bad);
    expect_errors(b, {{ParseError::kBadCount, 1}});
    EXPECT_FALSE(b.record) << bad;
  }
}

TEST(ParseLec, BadFields) {
  auto r = parse_lec("DIST,2,AN0,022E,7.94,8.03,0.00,3.44,AN1,92G0,7.95,0.00,0.00,5.49");
  expect_errors(r, {{ParseError::kBadAddress, 1}});
  EXPECT_EQ(r.epoch.ranges, (Ranges{kLecRanges[0]}));

  r = parse_lec("DIST,2,AN0,022E,7.94,8.03,0.00,3.44,AN1,9280,7.95,0.00,0.00,5.4x");
  expect_errors(r, {{ParseError::kBadNumber, 1}});
  EXPECT_EQ(r.epoch.ranges, (Ranges{kLecRanges[0]}));

  r = parse_lec("DIST,1,AN0,022E,7.94,,0.00,3.44");
  expect_errors(r, {{ParseError::kBadNumber, 1}});
  EXPECT_TRUE(r.epoch.ranges.empty());

  r = parse_lec("DIST,2,AN0,022E,7.94,8.03,0.00,3.44,AN2,9280,7.95,0.00,0.00,5.49");
  expect_errors(r, {{ParseError::kBadField, 1}});
  EXPECT_EQ(r.epoch.ranges, (Ranges{kLecRanges[0]}));

  r = parse_lec("DIST,1,AN0,022E,7.94,8.03,0.00,3.44,junk");
  expect_errors(r, {{ParseError::kBadField, 1}});
  EXPECT_EQ(r.epoch.ranges, (Ranges{kLecRanges[0]}));

  r = parse_lec("DIST,0,POS,1,2,3,101");  // quality above 100
  expect_errors(r, {{ParseError::kBadNumber, 1}});
  EXPECT_FALSE(r.epoch.position);

  r = parse_lec("DIST,0,POS,1,2,3,50,7");
  expect_errors(r, {{ParseError::kBadField, 1}});
}

TEST(ParseLec, NotARecord) {
  for (std::string_view s : {"", "lec", "dwm>", "Help      :  ? or help", "POS,1,2,3,4", "DIS"}) {
    const auto r = parse_lec(s);
    expect_errors(r, {{ParseError::kNotARecord, 1}});
    EXPECT_FALSE(r.record);
  }
}

TEST(ParseLec, ValueChecksRejectDistances) {
  auto r = parse_lec(
      "DIST,4,AN0,0001,0,0,0,-0.10,AN1,0002,0,0,0,nan,AN2,0003,0,0,0,100.01,AN3,0004,0,0,0,100.00");
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.rejected, 3u);
  EXPECT_EQ(r.epoch.ranges, (Ranges{{0x0004, 100.0, {}}}));

  r = parse_lec("DIST,2,AN0,0001,0,0,0,inf,AN1,0002,0,0,0,0.00", ParseLimits{50});
  EXPECT_EQ(r.rejected, 1u);
  EXPECT_EQ(r.epoch.ranges, (Ranges{{0x0002, 0.0, {}}}));

  r = parse_lec("DIST,1,AN0,0001,0,0,0,60.00", ParseLimits{50});
  EXPECT_EQ(r.rejected, 1u);
  EXPECT_TRUE(r.epoch.ranges.empty());
  EXPECT_TRUE(r.ok());
  EXPECT_TRUE(r.record);

  // A non-finite anchor coordinate is a bad number, not a rejected distance.
  r = parse_lec("DIST,1,AN0,0001,nan,0,0,1.00");
  expect_errors(r, {{ParseError::kBadNumber, 1}});
}

TEST(ParseLes, DocumentExample) {
  const auto r = parse_les(kLes);
  EXPECT_TRUE(r.ok());
  EXPECT_TRUE(r.record);
  EXPECT_EQ(r.epoch.format, Format::kLes);
  EXPECT_EQ(r.epoch.ranges, kLesRanges);
  ASSERT_TRUE(r.epoch.position);
  EXPECT_EQ(*r.epoch.position, (TagPosition{6.97, 5.17, -1.77, 53}));
}

TEST(ParseLes, WithoutEstimate) {
  const auto r = parse_les("022E[7.94,8.03,0.00]=3.38 9280[7.95,0.00,0.00]=5.49 le_us=3082");
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.epoch.ranges, (Ranges{kLesRanges[0], kLesRanges[1]}));
  EXPECT_FALSE(r.epoch.position);
}

TEST(ParseLes, Truncated) {
  // Cut inside the third anchor: two kept.
  auto r = parse_les("022E[7.94,8.03,0.00]=3.38 9280[7.95,0.00,0.00]=5.49 DCAE[0.00,8.0");
  expect_errors(r, {{ParseError::kTruncated, 1}});
  EXPECT_EQ(r.epoch.ranges, (Ranges{kLesRanges[0], kLesRanges[1]}));
  // Cut right after a distance: that anchor is not trusted.
  r = parse_les("022E[7.94,8.03,0.00]=3.38 9280[7.95,0.00,0.00]=5.4");
  expect_errors(r, {{ParseError::kTruncated, 1}});
  EXPECT_EQ(r.epoch.ranges, (Ranges{kLesRanges[0]}));
  // Cut inside est: ranges kept, position dropped.
  r = parse_les(kLes.substr(0, kLes.size() - 5));
  expect_errors(r, {{ParseError::kTruncated, 1}});
  EXPECT_EQ(r.epoch.ranges, kLesRanges);
  EXPECT_FALSE(r.epoch.position);
}

TEST(ParseLes, Glued) {
  // Cut inside a token, the next line starting right there.
  const std::string glued = "022E[7.94,8.03,0.00]=3.38 9280[7.9" + std::string(kLes);
  auto r = parse_les(glued);
  expect_errors(r, {{ParseError::kGlued, 1}});
  EXPECT_EQ(r.epoch.ranges, kLesRanges);
  // A complete record whose newline was lost, then the next one.
  r = parse_les(std::string(kLes) + " " + std::string(kLes));
  expect_errors(r, {{ParseError::kGlued, 1}});
  EXPECT_EQ(r.epoch.ranges, kLesRanges);
}

TEST(ParseLes, BadFieldsAndValueChecks) {
  auto r = parse_les("022E[7.94,8.03,0.00]=3.38 92X0[7.95,0.00,0.00]=5.49 le_us=1");
  expect_errors(r, {{ParseError::kBadAddress, 1}});
  EXPECT_EQ(r.epoch.ranges, (Ranges{kLesRanges[0]}));
  r = parse_les("022E[7.94,8.03,0.00]=3.3y 9280[7.95,0.00,0.00]=5.49 le_us=1");
  expect_errors(r, {{ParseError::kBadNumber, 1}});
  EXPECT_TRUE(r.epoch.ranges.empty());
  r = parse_les("022E[7.94,8.03,0.00]=-3.38 9280[7.95,0.00,0.00]=500 le_us=1");
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.rejected, 2u);
  EXPECT_TRUE(r.epoch.ranges.empty());
  for (std::string_view s : {"", "les", "hello world", "DIST,4,AN0"}) {
    expect_errors(parse_les(s), {{ParseError::kNotARecord, 1}});
  }
}

TEST(ParseLep, DocumentExampleAndBrokenLines) {
  auto r = parse_lep(kLep);
  EXPECT_TRUE(r.ok());
  EXPECT_TRUE(r.epoch.ranges.empty());
  ASSERT_TRUE(r.epoch.position);
  EXPECT_EQ(*r.epoch.position, (TagPosition{7.10, 5.24, -2.03, 53}));

  r = parse_lep("POS,7.10,5.2" + std::string(kLep));
  expect_errors(r, {{ParseError::kGlued, 1}});
  EXPECT_EQ(*r.epoch.position, (TagPosition{7.10, 5.24, -2.03, 53}));

  r = parse_lep("POS,7.10,5.24");
  expect_errors(r, {{ParseError::kTruncated, 1}});
  EXPECT_FALSE(r.epoch.position);

  expect_errors(parse_lep("POS,7.10,x,-2.03,53"), {{ParseError::kBadNumber, 1}});
  expect_errors(parse_lep("POS,7.10,5.24,-2.03,53,1"), {{ParseError::kBadField, 1}});
  expect_errors(parse_lep("lep"), {{ParseError::kNotARecord, 1}});
}

TEST(ParseLines, PlainFormat) {
  auto r = parse_lines("1A01,3.45");
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.epoch.format, Format::kLines);
  EXPECT_EQ(r.epoch.ranges, (Ranges{{0x1A01, 3.45, {}}}));
  r = parse_lines(" 0x1a02 , 12.5 , 80 \r");
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.epoch.ranges, (Ranges{{0x1A02, 12.5, 80}}));
  expect_errors(parse_lines("1A01,3.45,101"), {{ParseError::kBadNumber, 1}});
  expect_errors(parse_lines("1A01,abc"), {{ParseError::kBadNumber, 1}});
  expect_errors(parse_lines("12345,1.0"), {{ParseError::kBadAddress, 1}});
  expect_errors(parse_lines("1A01,1,2,3"), {{ParseError::kBadField, 1}});
  expect_errors(parse_lines("from: 1782 Range: 3.45 m"), {{ParseError::kNotARecord, 1}});
  r = parse_lines("1A01,-1");
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.rejected, 1u);
}

TEST(Formats, NamesRoundTrip) {
  for (Format f : {Format::kLec, Format::kLes, Format::kLep, Format::kLines, Format::kTlv}) {
    EXPECT_EQ(parse_format(to_string(f)), f);
  }
  EXPECT_FALSE(parse_format("binary"));
  EXPECT_FALSE(parse_line(Format::kTlv, "DIST,0").record);  // binary: not a line format
  EXPECT_EQ(to_string(ParseError::kBadCount), "bad_count");
  EXPECT_EQ(parse_line(Format::kLep, kLep).epoch.format, Format::kLep);
}

}  // namespace
}  // namespace uavloc::uwb
