// Model, completion rule, exit status, progress line and the run policy of each mode.
#include <gtest/gtest.h>

#include "fixture.hpp"
#include "uavloc/dashboard/json.hpp"
#include "uavloc/dashboard/model.hpp"
#include "uavloc/dashboard/table.hpp"

namespace uavloc::dashboard {
namespace {

constexpr int64_t kSec = 1'000'000'000;

// A mission with GD1, GD2 known from the truth, phase done, every estimate settled.
Snapshot complete_mission() {
  Snapshot s;
  s.mission.known = true;
  s.mission.phase = MissionPhase::kDone;
  s.mission.gd_count = 2;
  GdView g1 = test::gd("GD1", 0, 0);
  g1.estimates["lsq"] = test::estimate(0, 1, 1, 10, EstimateStatus::kFinal);
  g1.estimates["drf"] = test::estimate(kNaN, kNaN, kNaN, 2, EstimateStatus::kFailed, "too few");
  GdView g2 = test::gd("GD2", 10, 0);
  g2.estimates["lsq"] = test::estimate(10, 1, 1, 10, EstimateStatus::kFinal);
  g2.estimates["drf"] = test::estimate(10, 2, 1, 10, EstimateStatus::kFinal);
  s.gds = {g1, g2};
  finalize(s);
  return s;
}

// Issue 15: only the configured GDs and algorithms are rows and count toward completion; a key
// flood is counted in one line and memory stays bounded.
TEST(Model, OnlyTheConfiguredGdsAndAlgorithmsAreShownTheRestCounted) {
  Model m;
  m.restrict_to({"GD1", "GD2"}, {"lsq"});
  m.set_truth("GD1", 0, 0, 1);
  m.set_truth("GD2", 10, 0, 1);
  m.set_truth("GHOST", 5, 5, 1);
  m.set_estimate("GD1", "lsq", test::estimate(0, 1, 1, 10, EstimateStatus::kFinal));
  m.set_estimate("GD2", "lsq", test::estimate(10, 1, 1, 10, EstimateStatus::kFinal));
  m.set_estimate("GD1", "made-up", test::estimate(50, 50, 1, 10, EstimateStatus::kProvisional));
  for (int i = 0; i < 20000; ++i) m.set_range("flood" + std::to_string(i), i);
  MissionView mission;
  mission.phase = MissionPhase::kDone;
  mission.gd_count = 2;
  m.set_mission(mission);
  const Snapshot s = m.snapshot(1);
  ASSERT_EQ(s.gds.size(), 2u);
  EXPECT_EQ(s.algorithms(), std::vector<std::string>{"lsq"});
  EXPECT_TRUE(is_complete(s, "lsq"));  // the unknown algorithm is not waited for
  EXPECT_EQ(s.ignored.unknown_gds, Model::kMaxIgnoredIds);  // bounded
  EXPECT_EQ(s.ignored.unknown_algorithms, 1u);
  EXPECT_EQ(s.ignored.samples, 20002u);
  EXPECT_NE(render_table(s, "lsq").find("ignored: 1000+ unknown GDs, 1 unknown algorithm (20002 samples"),
            std::string::npos);
  const std::string json = report_json(s, {"lsq"});
  EXPECT_NE(json.find("\"ignored\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"unknown_gds\": 1000,"), std::string::npos) << json;
  EXPECT_NE(json.find("\"samples\": 20002"), std::string::npos) << json;
}

TEST(Model, KeepsTheLatestOfEachAndComputesErrors) {
  Model m;
  m.set_estimate("GD10", "lsq", test::estimate(63, 30, 1, 5, EstimateStatus::kProvisional));
  m.set_truth("GD10", 60, 26, 1);
  m.set_truth("GD2", 30, -26, 1);
  m.set_estimate("GD2", "lsq", test::estimate(0, 0, 1, 5, EstimateStatus::kProvisional));
  m.set_estimate("GD2", "lsq", test::estimate(33, -22, 1, 9, EstimateStatus::kFinal));  // replaces
  MissionView mission;
  mission.mission_id = "m1";
  mission.phase = MissionPhase::kFlying;
  m.set_mission(mission);
  DroneView d;
  d.drone_id = "drone1";
  d.x_m = 1;
  m.set_drone(d);
  d.x_m = 2;
  m.set_drone(d);
  ServiceView sv;
  sv.service = "localizer@h:1";
  sv.alive = true;
  m.set_service(sv);
  m.set_service_alive("localizer@h:1", false);
  m.set_service_alive("unknown@h:2", false);  // ignored

  const Snapshot s = m.snapshot(123);
  EXPECT_EQ(s.taken_ns, 123);
  EXPECT_TRUE(s.mission.known);
  EXPECT_EQ(s.mission.mission_id, "m1");
  ASSERT_EQ(s.gds.size(), 2u);
  EXPECT_EQ(s.gds[0].gd_id, "GD2");
  EXPECT_EQ(s.gds[1].gd_id, "GD10");
  EXPECT_EQ(s.gds[0].estimates.at("lsq").n, 9u);
  EXPECT_DOUBLE_EQ(s.gds[0].estimates.at("lsq").error_m, 5.0);
  EXPECT_DOUBLE_EQ(s.gds[1].estimates.at("lsq").error_m, 5.0);  // truth arrived after the estimate
  ASSERT_EQ(s.drones.size(), 1u);
  EXPECT_EQ(s.drones[0].x_m, 2.0);
  ASSERT_EQ(s.services.size(), 1u);
  EXPECT_FALSE(s.services[0].alive);
}

TEST(Completion, CompleteWhenDoneAndEverythingSettled) {
  const Snapshot s = complete_mission();
  EXPECT_TRUE(is_complete(s, "lsq"));
  EXPECT_TRUE(all_localized(s, "lsq"));
  EXPECT_EQ(exit_status(s, "lsq", false), kExitAllLocalized);
  EXPECT_FALSE(all_localized(s, "drf"));  // GD1 failed by drf
  EXPECT_EQ(exit_status(s, "drf", false), kExitNotAllLocalized);
  EXPECT_EQ(exit_status(s, "lsq", true), kExitTimeout);
}

TEST(Completion, NotCompleteWhileFlyingOrWithoutMission) {
  Snapshot s = complete_mission();
  s.mission.phase = MissionPhase::kFlying;
  EXPECT_FALSE(is_complete(s, "lsq"));
  s.mission = MissionView{};
  EXPECT_FALSE(is_complete(s, "lsq"));
}

TEST(Completion, WaitsForEveryAlgorithmSeen) {
  Snapshot s = complete_mission();
  s.gds[1].estimates["drf"].status = EstimateStatus::kProvisional;
  EXPECT_FALSE(is_complete(s, "lsq"));
  s.gds[1].estimates["drf"].status = EstimateStatus::kInsufficient;
  EXPECT_FALSE(is_complete(s, "lsq"));
  // An algorithm that estimated only some GDs holds completion back until it covers all.
  s = complete_mission();
  s.gds[0].estimates["ioc"] = test::estimate(0, 0, 1, 4, EstimateStatus::kFinal);
  EXPECT_FALSE(is_complete(s, "lsq"));
}

TEST(Completion, WaitsForThePrimaryAlgorithm) {
  Snapshot s = complete_mission();
  EXPECT_FALSE(is_complete(s, "robust"));  // never seen
  for (auto& gd : s.gds) gd.estimates.erase("lsq");
  EXPECT_FALSE(is_complete(s, "lsq"));
  EXPECT_FALSE(all_localized(s, "lsq"));
}

TEST(Completion, WaitsForEveryGdOfTheMission) {
  Snapshot s = complete_mission();
  s.mission.gd_count = 3;  // one GroundTruth sample still missing
  EXPECT_FALSE(is_complete(s, "lsq"));
  s = complete_mission();
  s.gds.clear();
  s.mission.gd_count = 0;
  EXPECT_FALSE(is_complete(s, "lsq"));
  EXPECT_FALSE(all_localized(s, "lsq"));  // no GD at all is not "all localized"
}

TEST(Completion, GdsWithoutTruthDoNotCount) {
  Snapshot s = complete_mission();
  GdView stray;
  stray.gd_id = "GD99";
  stray.estimates["lsq"] = test::estimate(5, 5, 1, 3, EstimateStatus::kProvisional);
  s.gds.push_back(stray);
  finalize(s);
  EXPECT_TRUE(is_complete(s, "lsq"));
  EXPECT_TRUE(all_localized(s, "lsq"));
  EXPECT_EQ(truth_gd_count(s), 2u);
}

TEST(Completion, ReportFlagsFollowTheRule) {
  const std::string done = report_json(complete_mission(), {"lsq"});
  EXPECT_NE(done.find("\"complete\": true"), std::string::npos);
  EXPECT_NE(done.find("\"all_localized\": true"), std::string::npos);
  const std::string by_drf = report_json(complete_mission(), {"drf"});
  EXPECT_NE(by_drf.find("\"complete\": true"), std::string::npos);  // drf settled everywhere
  EXPECT_NE(by_drf.find("\"all_localized\": false"), std::string::npos);  // but failed on GD1
  Snapshot flying = complete_mission();
  flying.mission.phase = MissionPhase::kFlying;
  EXPECT_NE(report_json(flying, {"lsq"}).find("\"complete\": false"), std::string::npos);
}

TEST(Ranges, SumOfTheUwbGatewaysOutCounters) {
  Snapshot s;
  EXPECT_FALSE(ranges_counted(s).has_value());
  ServiceView a;
  a.service = "gateway-uwb@a:1";
  a.kind = "gateway-uwb";
  a.counters = {{"published", 100}, {"parse_errors", 7}};
  ServiceView b = a;
  b.service = "gateway-uwb@b:2";
  b.counters = {{"published", 23}};
  ServiceView loc;
  loc.service = "localizer@c:3";
  loc.kind = "localizer";
  loc.counters = {{"published", 1000}};
  s.services = {loc};
  EXPECT_FALSE(ranges_counted(s).has_value());
  s.services = {a, b, loc};
  EXPECT_EQ(ranges_counted(s), 123u);
}

TEST(Progress, OneLineWithPhaseDronesRangesAndEstimates) {
  Snapshot s = test::finalized(test::fixed_snapshot());
  s.mission.phase = MissionPhase::kFlying;
  EXPECT_EQ(progress_line(s, "lsq"),
            "phase flying | drone1 (12.5, -4.2, 21.0) ok | drone2 (-3.5, 40.0, 0.0) lost"
            " | ranges 1200 | 4 GDs: lsq 3 final 1 prov, robust 1 final 0 prov");
  EXPECT_EQ(progress_line(Snapshot{}, "lsq"),
            "phase unknown | no drone | 0 GDs: lsq 0 final 0 prov");
}

TEST(RunPolicy, OnceFinishesAfterTheSettleTime) {
  const RunPolicy p(Mode::kOnce, 10 * kSec, 2.0, 600.0, "lsq");
  const Snapshot complete = complete_mission();
  EXPECT_EQ(p.decide(10 * kSec, complete), Decision::kContinue);  // completion does not matter
  EXPECT_EQ(p.decide(12 * kSec - 1, Snapshot{}), Decision::kContinue);
  EXPECT_EQ(p.decide(12 * kSec, Snapshot{}), Decision::kFinished);
}

TEST(RunPolicy, UntilCompleteFinishesOnCompletionOrTimesOut) {
  const RunPolicy p(Mode::kUntilComplete, 0, 2.0, 600.0, "lsq");
  const Snapshot complete = complete_mission();
  Snapshot flying = complete;
  flying.mission.phase = MissionPhase::kFlying;
  EXPECT_EQ(p.decide(1 * kSec, flying), Decision::kContinue);
  EXPECT_EQ(p.decide(1 * kSec, complete), Decision::kFinished);
  EXPECT_EQ(p.decide(600 * kSec, flying), Decision::kTimedOut);
  EXPECT_EQ(p.decide(600 * kSec, complete), Decision::kFinished);  // completion wins a tie
}

TEST(RunPolicy, LiveNeverStopsByItself) {
  const RunPolicy p(Mode::kLive, 0, 2.0, 1.0, "lsq");
  EXPECT_EQ(p.decide(1'000'000 * kSec, complete_mission()), Decision::kContinue);
}

}  // namespace
}  // namespace uavloc::dashboard
