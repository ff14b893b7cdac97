// Snapshot types: natural order, the ground-plane error, finalize().
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fixture.hpp"
#include "uavloc/dashboard/snapshot.hpp"

namespace uavloc::dashboard {
namespace {

TEST(NaturalSort, NumbersCompareByValue) {
  EXPECT_TRUE(natural_less("GD2", "GD10"));
  EXPECT_FALSE(natural_less("GD10", "GD2"));
  EXPECT_TRUE(natural_less("GD9", "GD10"));
  EXPECT_TRUE(natural_less("drone1", "drone2"));
  EXPECT_TRUE(natural_less("a2b10", "a2b11"));
  EXPECT_TRUE(natural_less("a2b9", "a10b1"));
}

TEST(NaturalSort, PrefixesAndTextCompareBytewise) {
  EXPECT_TRUE(natural_less("GD", "GD1"));
  EXPECT_TRUE(natural_less("GD1", "GD1a"));
  EXPECT_TRUE(natural_less("GA5", "GD1"));
  EXPECT_TRUE(natural_less("GD1", "GE0"));
  EXPECT_FALSE(natural_less("GD1", "GD1"));
}

TEST(NaturalSort, IsATotalOrderEvenForNaturallyEqualIds) {
  // "GD2" and "GD02" are naturally equal; the bytewise tie-break keeps them apart (map keys).
  EXPECT_NE(natural_less("GD2", "GD02"), natural_less("GD02", "GD2"));
  // Digit runs longer than any integer type do not overflow.
  EXPECT_TRUE(natural_less("GD99999999999999999999999", "GD100000000000000000000000"));
  EXPECT_TRUE(natural_less("GD0009", "GD10"));
}

TEST(NaturalSort, SortsAFieldOfGds) {
  std::vector<std::string> ids = {"GD10", "GD1", "GD3", "GD2", "GD11", "GD20", "GD9"};
  std::sort(ids.begin(), ids.end(), NaturalLess{});
  EXPECT_EQ(ids, (std::vector<std::string>{"GD1", "GD2", "GD3", "GD9", "GD10", "GD11", "GD20"}));
}

TEST(GroundError, IsTheHorizontalDistance) {
  EXPECT_DOUBLE_EQ(ground_error_m(3, 4, 0, 0), 5.0);
  EXPECT_DOUBLE_EQ(ground_error_m(-1, -1, 2, 3), 5.0);
  EXPECT_DOUBLE_EQ(ground_error_m(7.5, -2, 7.5, -2), 0.0);
  EXPECT_TRUE(std::isnan(ground_error_m(kNaN, 0, 0, 0)));
}

TEST(Finalize, SortsAndComputesErrorsAgainstTheTruthOnly) {
  const Snapshot s = test::finalized(test::fixed_snapshot());
  std::vector<std::string> ids;
  for (const auto& gd : s.gds) ids.push_back(gd.gd_id);
  EXPECT_EQ(ids, (std::vector<std::string>{"GD1", "GD2", "GD3", "GD10", "GD11"}));
  EXPECT_EQ(s.drones.front().drone_id, "drone1");
  EXPECT_EQ(s.services.front().service, "gateway-uwb@pi:7");

  // z does not enter the error: GD truths are at z = 1, estimates carry no z.
  EXPECT_DOUBLE_EQ(s.find_gd("GD1")->estimates.at("lsq").error_m, 0.625);
  EXPECT_DOUBLE_EQ(s.find_gd("GD1")->estimates.at("robust").error_m, 0.125);
  EXPECT_DOUBLE_EQ(s.find_gd("GD2")->estimates.at("lsq").error_m, 5.0);
  EXPECT_DOUBLE_EQ(s.find_gd("GD10")->estimates.at("lsq").error_m, 1.25);
  EXPECT_TRUE(std::isnan(s.find_gd("GD3")->estimates.at("lsq").error_m));   // no position
  EXPECT_TRUE(std::isnan(s.find_gd("GD11")->estimates.at("lsq").error_m));  // no truth
  EXPECT_EQ(s.find_gd("GD12"), nullptr);
  EXPECT_EQ(s.algorithms(), (std::vector<std::string>{"lsq", "robust"}));
}

TEST(Names, AreTheReportStrings) {
  EXPECT_EQ(to_string(MissionPhase::kPlanned), "planned");
  EXPECT_EQ(to_string(MissionPhase::kFlying), "flying");
  EXPECT_EQ(to_string(MissionPhase::kDone), "done");
  EXPECT_EQ(to_string(MissionPhase::kUnknown), "unknown");
  EXPECT_EQ(to_string(EstimateStatus::kInsufficient), "insufficient");
  EXPECT_EQ(to_string(EstimateStatus::kProvisional), "provisional");
  EXPECT_EQ(to_string(EstimateStatus::kFinal), "final");
  EXPECT_EQ(to_string(EstimateStatus::kFailed), "failed");
  EXPECT_EQ(to_string(LinkState::kOk), "ok");
  EXPECT_EQ(to_string(LinkState::kLost), "lost");
  EXPECT_EQ(to_string(LinkState::kUnknown), "unknown");
  EXPECT_EQ(to_string(ServiceState::kStarting), "starting");
  EXPECT_EQ(to_string(ServiceState::kRunning), "running");
  EXPECT_EQ(to_string(ServiceState::kDegraded), "degraded");
  EXPECT_EQ(to_string(ServiceState::kStopping), "stopping");
}

}  // namespace
}  // namespace uavloc::dashboard
