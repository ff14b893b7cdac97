// The runtime's DDS layer against real Cyclone DDS on loopback (CYCLONEDDS_URI from ctest).
#include <gtest/gtest.h>
#include <unistd.h>

#include "uavloc/runtime/topics.hpp"

namespace uavloc::dds {
namespace {

// A domain per test process so parallel ctest runs do not see each other.
dds_domainid_t test_domain() { return static_cast<dds_domainid_t>(100 + getpid() % 100); }

TEST(Dds, LateJoinerGetsTheWholeTransientLocalStream) {
  Participant writer_side(test_domain());
  Publication<uavloc_RangeSample> pub(writer_side);
  constexpr int kSamples = 5000;  // far more than the default durability-service depth of 1
  for (int i = 0; i < kSamples; ++i) {
    uavloc_RangeSample s{};
    copy_str(s.drone_id, "drone1");
    copy_str(s.gd_id, "GD1");
    s.seq = static_cast<uint32_t>(i);
    s.slant_m = i * 0.01;
    pub.writer.write(s);
  }
  Participant reader_side(test_domain());
  Subscription<uavloc_RangeSample> sub(reader_side);
  ASSERT_TRUE(pub.writer.wait_for_readers(1, std::chrono::seconds(10)));
  std::vector<uint32_t> seqs;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (seqs.size() < kSamples && std::chrono::steady_clock::now() < deadline) {
    WaitSet ws(reader_side);
    ReadCondition rc(sub.reader.handle());
    ws.attach(rc.handle(), 1);
    ws.wait(std::chrono::milliseconds(200));
    sub.reader.take([&](const Sample<uavloc_RangeSample>& s) {
      if (s.info.valid_data) seqs.push_back(s.data.seq);
    });
  }
  ASSERT_EQ(seqs.size(), static_cast<size_t>(kSamples));
  for (int i = 0; i < kSamples; ++i) EXPECT_EQ(seqs[static_cast<size_t>(i)], static_cast<uint32_t>(i));
}

TEST(Dds, StateTopicKeepsLatestPerInstance) {
  Participant p(test_domain() + 1);
  Publication<uavloc_GroundTruth> pub(p);
  for (int v = 0; v < 3; ++v) {
    for (const char* id : {"GD1", "GD2"}) {
      uavloc_GroundTruth g{};
      copy_str(g.gd_id, id);
      g.x_m = v;
      pub.writer.write(g);
    }
  }
  Subscription<uavloc_GroundTruth> sub(p);
  ASSERT_TRUE(pub.writer.wait_for_readers(1, std::chrono::seconds(10)));
  std::map<std::string, double> got;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (got.size() < 2 && std::chrono::steady_clock::now() < deadline) {
    sub.reader.take([&](const Sample<uavloc_GroundTruth>& s) {
      if (s.info.valid_data) got[s.data.gd_id] = s.data.x_m;
    });
    usleep(10000);
  }
  EXPECT_EQ(got, (std::map<std::string, double>{{"GD1", 2.0}, {"GD2", 2.0}}));
}

TEST(Dds, CheckThrowsWithTheCycloneMessage) {
  try {
    check(DDS_RETCODE_BAD_PARAMETER, "dds_thing");
    FAIL();
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("dds_thing: "), std::string::npos);
    EXPECT_EQ(e.code(), DDS_RETCODE_BAD_PARAMETER);
  }
}

}  // namespace
}  // namespace uavloc::dds
