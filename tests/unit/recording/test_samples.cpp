// Every topic type through the whole path the recorder and the replay take: IDL struct -> protobuf
// mirror -> .uavlog file -> protobuf mirror -> IDL struct, bit for bit.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <typeinfo>

#include "uavloc/recording/format.hpp"
#include "uavloc/recording/samples.hpp"
#include "uavloc/runtime/topics.hpp"

namespace uavloc::recording {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Zeroed (padding included, so that memcmp compares the fields), then filled.
template <class T>
T zeroed() {
  T t;
  std::memset(&t, 0, sizeof t);
  return t;
}

uavloc_DronePose pose() {
  auto p = zeroed<uavloc_DronePose>();
  dds::copy_str(p.drone_id, "drone-with-a-31-character-id-xx");  // the IDL bound
  p.stamp_ns = -1'700'000'000'123'456'789;
  p.x_m = 12.345678901234567;
  p.y_m = -0.0;
  p.z_m = 1e-300;
  p.lat_deg = 43.1122334455;
  p.lon_deg = 12.3344556677;
  p.alt_amsl_m = 312.5;
  p.alt_rel_m = 21.25;
  p.vx_mps = 10;
  p.vy_mps = -1.5;
  p.vz_mps = std::numeric_limits<double>::infinity();
  p.fix_type = 255;
  p.h_acc_m = std::numeric_limits<float>::quiet_NaN();
  p.v_acc_m = 0.75f;
  p.link = uavloc_LINK_LOST;
  p.usable = false;
  p.armed = true;
  p.seq = 0xFFFFFFFFu;
  return p;
}

uavloc_RangeSample range() {
  auto r = zeroed<uavloc_RangeSample>();
  dds::copy_str(r.drone_id, "drone1");
  dds::copy_str(r.gd_id, "GD10");
  r.stamp_ns = 1'700'000'000'000'000'001;
  r.slant_m = 23.456;
  r.quality = 87;
  r.seq = 12345;
  r.uwb_address = 0xFFFF;
  dds::copy_str(r.source, "tlv");
  return r;
}

uavloc_GroundTruth truth() {
  auto g = zeroed<uavloc_GroundTruth>();
  dds::copy_str(g.gd_id, "GD4");
  g.uwb_address = 0x1A04;
  g.x_m = -15;
  g.y_m = 0;
  g.z_m = 1;
  return g;
}

uavloc_DroneTruth drone_truth() {
  auto t = zeroed<uavloc_DroneTruth>();
  dds::copy_str(t.drone_id, "drone2");
  t.stamp_ns = 42;
  t.x_m = 1;
  t.y_m = 2;
  t.z_m = 21;
  t.rolling_x_m = 0.3;
  t.rolling_y_m = -0.4;
  t.altitude_err_m = 0.05;
  t.seq = 7;
  return t;
}

uavloc_MissionState mission() {
  auto m = zeroed<uavloc_MissionState>();
  dds::copy_str(m.mission_id, "paper-testbed");
  m.phase = uavloc_PHASE_DONE;
  m.stamp_ns = 99;
  m.altitude_m = 20;
  m.gd_height_m = 1;
  m.speed_mps = 10;
  m.scan_spacing_m = 10;
  m.waypoint_interval_m = 1;
  m.area_x_min_m = -20;
  m.area_x_max_m = 80;
  m.area_y_min_m = -50;
  m.area_y_max_m = 50;
  m.eps_s_m = 0.1;
  m.gamma_d_m = 0.8;
  m.gamma_h_m = 0.15;
  m.gd_count = 10;
  return m;
}

uavloc_PositionEstimate estimate() {
  auto e = zeroed<uavloc_PositionEstimate>();
  dds::copy_str(e.gd_id, "GD7");
  dds::copy_str(e.algorithm, "robust");
  e.stamp_ns = 5;
  e.x_m = 74.98765432109876;
  e.y_m = 0.0123;
  e.z_m = 1;
  e.cov_xx = 0.04;
  e.cov_xy = -0.001;
  e.cov_yy = kNaN;
  e.bound_m = kNaN;
  e.measurements = 812;
  e.status = uavloc_STATUS_FAILED;
  dds::copy_str(e.reason, std::string(200, 'r'));  // truncated to the IDL bound of 127
  return e;
}

struct Health {
  uavloc_ServiceHealth h = zeroed<uavloc_ServiceHealth>();
  std::vector<uavloc_Counter> counters;
  Health() {
    dds::copy_str(h.service_id, "gateway-uwb@station:1234");
    dds::copy_str(h.kind, "gateway-uwb");
    h.state = uavloc_SERVICE_DEGRADED;
    h.stamp_ns = 77;
    h.pid = 1234;
    for (int i = 0; i < 32; ++i) {
      auto c = zeroed<uavloc_Counter>();
      dds::copy_str(c.name, "counter_" + std::to_string(i));
      c.value = i == 31 ? std::numeric_limits<uint64_t>::max() : static_cast<uint64_t>(i) * 1000;
      counters.push_back(c);
    }
    h.counters._buffer = counters.data();
    h.counters._length = h.counters._maximum = 32;
    dds::copy_str(h.last_error, "serial device vanished");
  }
};

template <class T>
Record record_of(const T& s) {
  Record r;
  r.set_topic(dds::TopicTraits<T>::name());
  r.set_receive_ns(1);
  to_proto(s, *Mirror<T>::mutable_get(r));
  return r;
}

template <class T>
void expect_same(const T& a, const T& b) {
  EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0) << typeid(T).name();
}

TEST(RecordingSamples, EveryTopicTypeRoundTripsThroughAFile) {
  std::string path = (fs::temp_directory_path() / "uavloc-samples.XXXXXX").string();
  const int fd = mkstemp(path.data());
  ASSERT_GE(fd, 0);
  close(fd);
  const Health health;
  {
    Writer w(path, Header{}, true);
    w.write(record_of(pose()));
    w.write(record_of(range()));
    w.write(record_of(truth()));
    w.write(record_of(drone_truth()));
    w.write(record_of(mission()));
    w.write(record_of(estimate()));
    w.write(record_of(health.h));
  }
  Reader reader(path);
  std::vector<Record> rs;
  Record r;
  while (reader.next(r)) rs.push_back(r);
  fs::remove(path);
  ASSERT_EQ(rs.size(), 7u);

  uavloc_DronePose p;
  from_proto(Mirror<uavloc_DronePose>::get(rs[0]), p);
  expect_same(p, pose());
  EXPECT_TRUE(std::signbit(p.y_m));  // -0.0 kept
  EXPECT_TRUE(std::isnan(p.h_acc_m));
  uavloc_RangeSample rg;
  from_proto(Mirror<uavloc_RangeSample>::get(rs[1]), rg);
  expect_same(rg, range());
  uavloc_GroundTruth g;
  from_proto(Mirror<uavloc_GroundTruth>::get(rs[2]), g);
  expect_same(g, truth());
  uavloc_DroneTruth t;
  from_proto(Mirror<uavloc_DroneTruth>::get(rs[3]), t);
  expect_same(t, drone_truth());
  uavloc_MissionState m;
  from_proto(Mirror<uavloc_MissionState>::get(rs[4]), m);
  expect_same(m, mission());
  uavloc_PositionEstimate e;
  from_proto(Mirror<uavloc_PositionEstimate>::get(rs[5]), e);
  expect_same(e, estimate());
  EXPECT_EQ(std::strlen(e.reason), 127u);

  uavloc_ServiceHealth h;
  std::vector<uavloc_Counter> storage;
  from_proto(Mirror<uavloc_ServiceHealth>::get(rs[6]), h, storage);
  EXPECT_STREQ(h.service_id, health.h.service_id);
  EXPECT_STREQ(h.kind, health.h.kind);
  EXPECT_EQ(h.state, health.h.state);
  EXPECT_EQ(h.stamp_ns, health.h.stamp_ns);
  EXPECT_EQ(h.pid, health.h.pid);
  EXPECT_STREQ(h.last_error, health.h.last_error);
  ASSERT_EQ(h.counters._length, 32u);
  EXPECT_EQ(h.counters._buffer, storage.data());
  EXPECT_FALSE(h.counters._release);
  for (size_t i = 0; i < 32; ++i) expect_same(h.counters._buffer[i], health.counters[i]);
}

TEST(RecordingSamples, MirrorCasesAndTopicNamesAgreeWithTheDdsTopics) {
  int n = 0;
  for_each_topic_type([&](auto* tag) {
    using T = std::remove_pointer_t<decltype(tag)>;
    EXPECT_EQ(topic_name(Mirror<T>::kCase), dds::TopicTraits<T>::name());
    ++n;
  });
  EXPECT_EQ(n, 7);
  EXPECT_EQ(all_topics().size(), 7u);
}

TEST(RecordingSamples, HealthCountersBeyondTheIdlBoundAreDropped) {
  ServiceHealth p;
  for (int i = 0; i < 70; ++i) p.add_counters()->set_value(static_cast<uint64_t>(i));
  uavloc_ServiceHealth h;
  std::vector<uavloc_Counter> storage;
  from_proto(p, h, storage);
  EXPECT_EQ(h.counters._length, kMaxHealthCounters);
  EXPECT_EQ(h.counters._buffer[kMaxHealthCounters - 1].value, kMaxHealthCounters - 1);
}

}  // namespace
}  // namespace uavloc::recording
