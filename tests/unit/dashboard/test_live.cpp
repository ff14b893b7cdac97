// The live full-screen frame on fixed snapshots: golden frames at 80x24 and 120x30, the size
// limits at any terminal size, keys, sorting, colour only when asked.
#include <gtest/gtest.h>

#include "fixture.hpp"
#include "uavloc/dashboard/live.hpp"

namespace uavloc::dashboard {
namespace {

std::string join(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

LiveOptions options(size_t w, size_t h) {
  LiveOptions o;
  o.width = w;
  o.height = h;
  return o;
}

TEST(VisibleWidth, IgnoresEscapesCountsUtf8Once) {
  EXPECT_EQ(visible_width("abc"), 3u);
  EXPECT_EQ(visible_width("\x1b[31mab\x1b[0m"), 2u);
  EXPECT_EQ(visible_width("\xc2\xb5m"), 2u);  // "µm"
}

TEST(ProgressBar, Fractions) {
  EXPECT_EQ(progress_bar(0, 12), "[----------]");
  EXPECT_EQ(progress_bar(0.5, 12), "[#####-----]");
  EXPECT_EQ(progress_bar(1.5, 12), "[##########]");
  EXPECT_EQ(progress_bar(kNaN, 6), "[----]");
  EXPECT_EQ(progress_bar(1, 1), "[#]");
}

TEST(LiveFrame, FitsEveryTerminalSize) {
  const Snapshot s = test::finalized(test::fixed_snapshot());
  for (size_t w : {20, 40, 79, 80, 92, 93, 100, 132, 200}) {
    for (size_t h : {3, 10, 24, 30, 50}) {
      for (bool colour : {false, true}) {
        for (bool full_map : {false, true}) {
          LiveOptions o = options(w, h);
          o.colour = colour;
          o.full_map = full_map;
          const auto frame = render_live(s, o);
          EXPECT_LE(frame.size(), h) << w << "x" << h;
          for (const auto& line : frame) {
            EXPECT_LE(visible_width(line), w) << w << "x" << h << ": " << line;
            if (!colour) {
              EXPECT_EQ(line.find('\x1b'), std::string::npos) << line;
            }
          }
        }
      }
    }
  }
}

TEST(LiveFrame, ShowsEveryGdDroneAndService) {
  const Snapshot s = test::finalized(test::fixed_snapshot());
  const std::string f = join(render_live(s, options(80, 24)));
  for (const char* id : {"GD1 ", "GD2 ", "GD3 ", "GD10", "GD11", "drone1", "drone2",
                         "localizer@station:42", "gateway-uwb@pi:7"}) {
    EXPECT_NE(f.find(id), std::string::npos) << id << " missing in\n" << f;
  }
  EXPECT_NE(f.find("[##-------]  25%"), std::string::npos);  // drone1 at 25 % of its path
  EXPECT_NE(f.find(" 25%"), std::string::npos);
  EXPECT_NE(f.find("DEAD"), std::string::npos);   // gateway-uwb is not alive
}

TEST(LiveFrame, TooSmallSaysWhatIsMissing) {
  const Snapshot s = test::finalized(test::fixed_snapshot());
  const auto frame = render_live(s, options(80, 12));
  ASSERT_EQ(frame.size(), 12u);
  EXPECT_NE(frame.back().find("more lines: enlarge the terminal"), std::string::npos);
}

TEST(LiveKeys, AlgorithmSortMapQuit) {
  const Snapshot s = test::finalized(test::fixed_snapshot());
  LiveOptions o = options(80, 24);
  EXPECT_EQ(apply_key('a', s, o), KeyAction::kChanged);
  EXPECT_EQ(o.map_algorithm, "robust");
  EXPECT_EQ(apply_key('a', s, o), KeyAction::kChanged);
  EXPECT_EQ(o.map_algorithm, "lsq");  // wraps
  EXPECT_EQ(apply_key('A', s, o), KeyAction::kChanged);
  EXPECT_EQ(o.map_algorithm, "robust");
  EXPECT_EQ(apply_key('s', s, o), KeyAction::kChanged);
  EXPECT_EQ(o.sort, SortKey::kError);
  EXPECT_EQ(apply_key('s', s, o), KeyAction::kChanged);
  EXPECT_EQ(o.sort, SortKey::kAge);
  EXPECT_EQ(apply_key('s', s, o), KeyAction::kChanged);
  EXPECT_EQ(o.sort, SortKey::kId);
  EXPECT_EQ(apply_key('m', s, o), KeyAction::kChanged);
  EXPECT_TRUE(o.full_map);
  EXPECT_EQ(apply_key('x', s, o), KeyAction::kNone);
  EXPECT_EQ(apply_key('q', s, o), KeyAction::kQuit);
}

// Row order of the GD table, by the first column.
std::vector<std::string> gd_order(const std::vector<std::string>& frame) {
  std::vector<std::string> ids;
  for (const auto& l : frame) {
    if (l.rfind("GD", 0) == 0 && l.rfind("GD ", 0) != 0) ids.push_back(l.substr(0, l.find(' ')));
  }
  return ids;
}

TEST(LiveSort, ByErrorAndByAge) {
  const Snapshot s = test::finalized(test::fixed_snapshot());
  LiveOptions o = options(80, 24);
  using V = std::vector<std::string>;
  EXPECT_EQ(gd_order(render_live(s, o)), (V{"GD1", "GD2", "GD3", "GD10", "GD11"}));
  o.sort = SortKey::kError;  // lsq errors: GD2 5, GD10 1.25, GD1 0.625, the rest unknown
  EXPECT_EQ(gd_order(render_live(s, o)), (V{"GD2", "GD10", "GD1", "GD3", "GD11"}));
  o.sort = SortKey::kAge;  // last range: GD10 22 s ago, GD2 3 s, GD1 0.4 s, the rest never
  EXPECT_EQ(gd_order(render_live(s, o)), (V{"GD10", "GD2", "GD1", "GD3", "GD11"}));
}

TEST(GoldenLive, Frame80x24) {
  test::expect_golden(join(render_live(test::finalized(test::fixed_snapshot()), options(80, 24))),
                      "live_80x24.txt");
}

TEST(GoldenLive, Frame120x30WithMap) {
  test::expect_golden(join(render_live(test::finalized(test::fixed_snapshot()), options(120, 30))),
                      "live_120x30.txt");
}

TEST(GoldenLive, FullMap) {
  LiveOptions o = options(80, 24);
  o.full_map = true;
  o.map_algorithm = "robust";
  test::expect_golden(join(render_live(test::finalized(test::fixed_snapshot()), o)),
                      "live_map_80x24.txt");
}

}  // namespace
}  // namespace uavloc::dashboard
