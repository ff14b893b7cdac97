#include <gtest/gtest.h>

#include <sstream>

#include "fixture.hpp"
#include "uavloc/dashboard/csv.hpp"

namespace uavloc::dashboard {
namespace {

TEST(Csv, FieldQuoting) {
  EXPECT_EQ(csv_field("GD1"), "GD1");
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"x\""), "\"say \"\"x\"\"\"");
  EXPECT_EQ(csv_field("two\nlines"), "\"two\nlines\"");
}

TEST(Csv, OneRowPerGdAndAlgorithm) {
  const Snapshot s = test::finalized(test::fixed_snapshot());
  const std::string csv = render_csv(s, "lsq");
  // 5 GDs x 2 algorithms + header; the robust reason holds a newline inside quotes.
  size_t rows = 0;
  bool quoted = false;
  for (char c : csv) {
    if (c == '"') quoted = !quoted;
    if (c == '\n' && !quoted) ++rows;
  }
  EXPECT_EQ(rows, 1u + 5 * 2);
  EXPECT_NE(csv.find("GD3,60.000,-26.000,1.000,robust,0,none,"), std::string::npos);
  // A primary that has no estimate at all still gets its rows.
  EXPECT_NE(render_csv(s, "scan").find("GD1,0.000,-26.000,1.000,scan,1,none"), std::string::npos);
}

TEST(GoldenCsv, FixedSnapshot) {
  test::expect_golden(render_csv(test::finalized(test::fixed_snapshot()), "lsq"), "export.csv");
}

}  // namespace
}  // namespace uavloc::dashboard
