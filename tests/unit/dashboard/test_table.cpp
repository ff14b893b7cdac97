// Table view: golden output and the 100-column limit.
#include <gtest/gtest.h>

#include <sstream>

#include "fixture.hpp"
#include "uavloc/dashboard/table.hpp"

namespace uavloc::dashboard {
namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

TEST(Table, GoldenFile) {
  test::expect_golden(render_table(test::finalized(test::fixed_snapshot()), "lsq"), "table.txt");
}

TEST(Table, ShowsThePrimaryAlgorithmsEstimates) {
  const Snapshot s = test::finalized(test::fixed_snapshot());
  const std::string lsq = render_table(s, "lsq");
  const std::string robust = render_table(s, "robust");
  EXPECT_NE(lsq.find("0.38  -25.50    0.62"), std::string::npos) << lsq;     // GD1 by lsq
  EXPECT_NE(robust.find("0.00  -26.12    0.12"), std::string::npos) << robust;  // GD1 by robust
  EXPECT_NE(robust.find("no estimate"), std::string::npos) << robust;  // GD3 has lsq only
}

TEST(Table, EveryLineFitsTheWidthEvenWithHostileContent) {
  Snapshot s = test::fixed_snapshot();
  s.mission.mission_id = std::string(150, 'M');
  s.mission.altitude_m = 1e300;
  s.gds[0].gd_id = "GD-with-a-very-long-identifier-that-never-ends";
  s.gds[0].truth_x_m = -123456789012.5;
  s.gds[0].estimates["lsq"] = test::estimate(
      1e200, -1e-200, 99999999.99, 4'000'000'000u, EstimateStatus::kProvisional,
      "a reason that is much longer than the reason column \xe2\x82\xac\xe2\x82\xac\xe2\x82\xac");
  s.gds[0].estimates[std::string(40, 'A')] = test::estimate(1, 1, 1, 1, EstimateStatus::kFinal);
  s.drones[0].drone_id = std::string(60, 'D') + "\n\t";
  s.drones[0].y_m = -1e15;
  for (int i = 0; i < 30; ++i) s.services[0].counters["counter_" + std::to_string(i)] = 1u << 31;
  s.services[1].last_error = std::string(300, 'E');
  finalize(s);
  const std::string table = render_table(s, "lsq");
  for (const auto& l : lines_of(table)) {
    EXPECT_LE(l.size(), kTableWidth) << l;
    for (char c : l) EXPECT_GE(static_cast<unsigned char>(c), 0x20u) << "control char in: " << l;
  }
  // Cuts end in '~' and do not split the multi-byte euro sign.
  EXPECT_NE(table.find("~"), std::string::npos);
  EXPECT_EQ(table.find("\xe2\x82~"), std::string::npos);
  EXPECT_EQ(table.find("\xe2~"), std::string::npos);
}

TEST(Table, EmptySnapshotSaysWhatIsMissing) {
  const std::string t = render_table(Snapshot{}, "lsq");
  EXPECT_NE(t.find("no MissionState received"), std::string::npos) << t;
  EXPECT_NE(t.find("no GroundTruth or PositionEstimate received"), std::string::npos) << t;
  EXPECT_NE(t.find("no DronePose received"), std::string::npos) << t;
  EXPECT_NE(t.find("no ServiceHealth received"), std::string::npos) << t;
}

TEST(FormatUtc, MillisecondsInUtc) {
  EXPECT_EQ(format_utc(1'700'000'123'456'789'000), "2023-11-14T22:15:23.456Z");
  EXPECT_EQ(format_utc(0), "-");
}

}  // namespace
}  // namespace uavloc::dashboard
