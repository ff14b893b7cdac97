// The access table (deploy/security/access.table) and the identity every participant declares.
#include <gtest/gtest.h>

#include "uavloc/runtime/access.hpp"
#include "uavloc/runtime/admission.hpp"

namespace uavloc::access {
namespace {

TEST(AccessTable, TheShippedTableGivesEachTopicItsOneProducerAndReplay) {
  const Table& t = Table::builtin();
  EXPECT_EQ(t.publishers_of("DronePose"), "gateway-mavlink, replay");
  EXPECT_EQ(t.publishers_of("RangeSample"), "gateway-uwb, replay");
  EXPECT_EQ(t.publishers_of("PositionEstimate"), "localizer, replay");
  EXPECT_EQ(t.publishers_of("MissionState"), "survey, replay");
  EXPECT_EQ(t.publishers_of("GroundTruth"), "survey, replay");
  EXPECT_EQ(t.publishers_of("DroneTruth"), "field-sim, replay");
  // Read-only kinds write nothing but their health.
  for (const char* kind : {"dashboard", "recorder", "health"}) {
    const Grant* g = t.find(kind);
    ASSERT_NE(g, nullptr) << kind;
    EXPECT_EQ(g->pub, std::set<std::string>{"ServiceHealth"}) << kind;
  }
  EXPECT_TRUE(t.may_subscribe("dashboard", "PositionEstimate"));
  EXPECT_FALSE(t.may_subscribe("gateway-uwb", "PositionEstimate"));
  EXPECT_FALSE(t.may_publish("dashboard", "PositionEstimate"));
  EXPECT_FALSE(t.may_publish("nobody", "ServiceHealth"));
}

TEST(AccessTable, RejectsUnknownTopicsDuplicatesAndMissingSections) {
  EXPECT_NO_THROW(Table::parse("a pub: DronePose sub: -\n"));
  EXPECT_THROW(Table::parse("a pub: DronePoze sub: -\n"), std::invalid_argument);
  EXPECT_THROW(Table::parse("a pub: - sub: -\na pub: - sub: -\n"), std::invalid_argument);
  EXPECT_THROW(Table::parse("a pub: DronePose\n"), std::invalid_argument);
  EXPECT_THROW(Table::parse("a DronePose\n"), std::invalid_argument);
  EXPECT_THROW(Table::parse("# only a comment\n"), std::invalid_argument);
  try {
    Table::parse("a pub: - sub: -\n\nb pub: Nope sub: -\n");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
  const Table star = Table::parse("r pub: - sub: *   # comment\n");
  EXPECT_EQ(star.find("r")->sub.size(), topics().size());
}

TEST(Identity, RoundTripsAndRefusesWhatIsNotOurs) {
  const auto id = decode(encode({"localizer", "localizer@host:12"}));
  ASSERT_TRUE(id);
  EXPECT_EQ(id->kind, "localizer");
  EXPECT_EQ(id->service_id, "localizer@host:12");
  EXPECT_FALSE(decode(""));
  EXPECT_FALSE(decode("ros2 node=foo"));
  EXPECT_FALSE(decode("uavloc kind= id=x"));
  EXPECT_FALSE(decode("uavloc kind=localizer"));
}

TEST(RunId, FormatsAndParsesHexNeverZero) {
  EXPECT_EQ(format_run_id(0x841b650d36644bb9ULL), "841b650d36644bb9");
  EXPECT_EQ(parse_run_id("841b650d36644bb9"), 0x841b650d36644bb9ULL);
  EXPECT_EQ(parse_run_id("00000000DEADBEEF"), 0xdeadbeefULL);
  EXPECT_FALSE(parse_run_id("0"));
  EXPECT_FALSE(parse_run_id(""));
  EXPECT_FALSE(parse_run_id("12345678901234567"));
  EXPECT_FALSE(parse_run_id("xyz"));
  EXPECT_NE(new_run_id(), new_run_id());
  EXPECT_NE(new_run_id(), 0u);
}

}  // namespace
}  // namespace uavloc::access
