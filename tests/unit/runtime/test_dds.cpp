// The runtime's DDS layer against real Cyclone DDS on loopback (CYCLONEDDS_URI from ctest).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>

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

// DDS's own statuses, summed over a participant's readers and writers (what every service puts in
// its health as dds_incompatible_qos / dds_sample_rejected / dds_sample_lost).
TEST(Dds, StatusTotalsCountIncompatibleQosAndRejectedSamples) {
  Participant p(test_domain());
  Topic<uavloc_RangeSample> topic(p, qos::sensor_stream(), "StatusTotalsTest");
  EXPECT_EQ(status_totals(p.handle()).incompatible_qos, 0u);
  // A best-effort writer and a reader that requires reliability: no match, on both sides.
  Qos best_effort, reliable;
  dds_qset_reliability(best_effort.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_reliability(reliable.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  Writer<uavloc_RangeSample> w(p, topic, &best_effort);
  Reader<uavloc_RangeSample> strict(p, topic, &reliable);
  // A best-effort reader that keeps at most 2 samples and is never read: the rest rejected.
  Qos small;
  dds_qset_reliability(small.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(small.get(), DDS_HISTORY_KEEP_ALL, 0);
  dds_qset_resource_limits(small.get(), 2, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  Reader<uavloc_RangeSample> full(p, topic, &small);
  ASSERT_TRUE(w.wait_for_readers(1, std::chrono::seconds(10)));
  for (int i = 0; i < 10; ++i) {
    uavloc_RangeSample s{};
    copy_str(s.gd_id, "GD" + std::to_string(i));
    w.write(s);
  }
  // Totals since creation; the topic is named by the call that saw a total grow.
  StatusTotals t;
  std::string qos_topic, rejected_topic;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    t = status_totals(p.handle());
    if (!t.incompatible_qos_topic.empty()) qos_topic = t.incompatible_qos_topic;
    if (!t.sample_rejected_topic.empty()) rejected_topic = t.sample_rejected_topic;
  } while ((t.incompatible_qos < 2 || t.sample_rejected < 8) && std::chrono::steady_clock::now() < deadline);
  EXPECT_EQ(t.incompatible_qos, 2u);  // the reader's requested and the writer's offered
  EXPECT_EQ(qos_topic, "StatusTotalsTest");
  EXPECT_EQ(t.sample_rejected, 8u);
  EXPECT_EQ(rejected_topic, "StatusTotalsTest");
  EXPECT_EQ(t.sample_lost, 0u);
}

}  // namespace
}  // namespace uavloc::dds
