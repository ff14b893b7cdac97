// The ground station (ground_station.hpp) against a fake link and a fake clock: what it sends
// (decoded by the generated MAVLink library's own parser) and what it reports, second by second.
#include <gtest/gtest.h>

#include <map>
#include <vector>

#include "uavloc/mavlink/ground_station.hpp"

namespace uavloc::mav {
namespace {

const geo::Geodetic kHome{43.1107, 12.3892, 300.0};
constexpr int64_t kMs = 1'000'000, kSec = 1'000'000'000;
constexpr int64_t kUtc0 = 1'765'000'000 * kSec;
constexpr uint8_t kDrone = 7;

// What the station sent, parsed back with mavlink_parse_char on a channel of its own.
struct FakeLink {
  std::vector<mavlink_message_t> sent;
  mavlink_status_t status{};
  void write(const uint8_t* d, size_t n) {
    mavlink_message_t m;
    for (size_t i = 0; i < n; ++i)
      if (mavlink_parse_char(MAVLINK_COMM_2, d[i], &m, &status)) sent.push_back(m);
  }
  size_t count(uint32_t msgid) const {
    size_t c = 0;
    for (const auto& m : sent) c += m.msgid == msgid ? 1 : 0;
    return c;
  }
  // The SET_MESSAGE_INTERVAL requests: msgid -> interval (us), counting rounds of requests.
  std::map<uint32_t, float> intervals(size_t* rounds = nullptr) const {
    std::map<uint32_t, float> out;
    size_t n = 0;
    for (const auto& m : sent) {
      if (m.msgid != MAVLINK_MSG_ID_COMMAND_LONG) continue;
      mavlink_command_long_t c;
      mavlink_msg_command_long_decode(&m, &c);
      if (c.command != MAV_CMD_SET_MESSAGE_INTERVAL) continue;
      EXPECT_EQ(c.target_system, kDrone);
      out[static_cast<uint32_t>(c.param1)] = c.param2;
      ++n;
    }
    if (rounds) *rounds = n / 4;
    return out;
  }
};

struct Recorder : GroundStationListener {
  std::vector<Pose> poses;
  int ups = 0, regained = 0, losses = 0, reboots = 0;
  std::optional<double> home_from_config_m;
  void on_pose(const Pose& p) override { poses.push_back(p); }
  void on_link_up(uint8_t sysid, bool again) override {
    EXPECT_EQ(sysid, kDrone);
    ++ups;
    regained += again ? 1 : 0;
  }
  void on_link_lost() override { ++losses; }
  void on_autopilot_home(const geo::Geodetic&, double d) override { home_from_config_m = d; }
  void on_reboot() override { ++reboots; }
};

// The autopilot's side: frames to feed, as bytes.
std::vector<uint8_t> bytes_of(const mavlink_message_t& m) {
  std::vector<uint8_t> b(MAVLINK_MAX_PACKET_LEN);
  b.resize(mavlink_msg_to_send_buffer(b.data(), &m));
  return b;
}
mavlink_message_t heartbeat() {
  mavlink_message_t m;
  mavlink_msg_heartbeat_pack_chan(kDrone, 1, MAVLINK_COMM_3, &m, MAV_TYPE_QUADROTOR, MAV_AUTOPILOT_ARDUPILOTMEGA,
                                  MAV_MODE_FLAG_SAFETY_ARMED, 0, MAV_STATE_ACTIVE);
  return m;
}
mavlink_message_t position(uint32_t boot_ms) {
  mavlink_message_t m;
  mavlink_msg_global_position_int_pack_chan(kDrone, 1, MAVLINK_COMM_3, &m, boot_ms, 431107000, 123892000, 320000,
                                            20000, 0, 0, 0, 0);
  return m;
}
mavlink_message_t home_position(double north_m) {
  const auto g = geo::EnuFrame(kHome).to_geodetic({0, north_m, 0});
  mavlink_message_t m;
  mavlink_msg_home_position_pack_chan(kDrone, 1, MAVLINK_COMM_3, &m, static_cast<int32_t>(std::llround(g.lat_deg * 1e7)),
                                      static_cast<int32_t>(std::llround(g.lon_deg * 1e7)), 300000, 0, 0, 0, nullptr,
                                      0, 0, 0, 0);
  return m;
}

class GroundStationTest : public ::testing::Test {
 protected:
  GroundStationTest() : station_(geo::EnuFrame(kHome), params(), nullptr,
                                 [this](const uint8_t* d, size_t n) { link_.write(d, n); }, events_) {}
  static GroundStation::Params params() {
    GroundStation::Params p;
    p.tracker.heartbeat_timeout_ns = 3 * kSec;
    p.datagrams = true;
    return p;
  }
  // One read at t (ms after the start): the frames, or a timed-out read.
  void at(int64_t t_ms, std::initializer_list<mavlink_message_t> frames = {}) {
    std::vector<uint8_t> b;
    for (const auto& m : frames) {
      const auto f = bytes_of(m);
      b.insert(b.end(), f.begin(), f.end());
    }
    station_.on_read(b.data(), b.size(), kUtc0 + t_ms * kMs, t_ms * kMs);
  }
  FakeLink link_;
  Recorder events_;
  GroundStation station_;
};

TEST_F(GroundStationTest, HeartbeatsAt1HzThenTimesyncAndStreamRequestsOnceTheAutopilotIsHeard) {
  for (int64_t t = 0; t < 3000; t += 100) at(t);  // nobody there yet
  EXPECT_EQ(link_.count(MAVLINK_MSG_ID_HEARTBEAT), 3u);
  EXPECT_EQ(link_.count(MAVLINK_MSG_ID_TIMESYNC), 0u);
  EXPECT_TRUE(link_.intervals().empty());
  mavlink_heartbeat_t hb;
  mavlink_msg_heartbeat_decode(&link_.sent.front(), &hb);
  EXPECT_EQ(hb.type, MAV_TYPE_GCS);
  EXPECT_EQ(link_.sent.front().sysid, kGcsSysid);

  at(3000, {heartbeat()});
  EXPECT_EQ(events_.ups, 1);
  const auto iv = link_.intervals();
  EXPECT_EQ(iv.at(MAVLINK_MSG_ID_GLOBAL_POSITION_INT), 100000.f);
  EXPECT_EQ(iv.at(MAVLINK_MSG_ID_GPS_RAW_INT), 100000.f);
  EXPECT_EQ(iv.at(MAVLINK_MSG_ID_HOME_POSITION), 1000000.f);
  EXPECT_EQ(iv.at(MAVLINK_MSG_ID_SYSTEM_TIME), 1000000.f);
  // The 1 Hz tick at 3 s also asks for the time: TIMESYNC with ts1 = our UTC then.
  ASSERT_EQ(link_.count(MAVLINK_MSG_ID_TIMESYNC), 1u);
  for (const auto& m : link_.sent)
    if (m.msgid == MAVLINK_MSG_ID_TIMESYNC) {
      mavlink_timesync_t ts;
      mavlink_msg_timesync_decode(&m, &ts);
      EXPECT_EQ(ts.tc1, 0);
      EXPECT_EQ(ts.ts1, kUtc0 + 3000 * kMs);
    }
}

TEST_F(GroundStationTest, AsksAgainWhileNoPositionComesButNotWhileTheyFlow) {
  at(0, {heartbeat()});
  size_t rounds = 0;
  link_.intervals(&rounds);
  EXPECT_EQ(rounds, 1u);
  // Positions at 10 Hz for 5 s: no new request.
  for (int64_t t = 100; t <= 5000; t += 100) at(t, t % 1000 == 0 ? std::initializer_list<mavlink_message_t>{heartbeat(), position(static_cast<uint32_t>(t))}
                                                                 : std::initializer_list<mavlink_message_t>{position(static_cast<uint32_t>(t))});
  link_.intervals(&rounds);
  EXPECT_EQ(rounds, 1u);
  EXPECT_EQ(events_.poses.size(), 50u);
  // The stream stops (a lost request, the autopilot stopped it); heartbeats go on: asked again on
  // the 1 Hz tick once more than 2 s passed since the last position or request: at 8 s, 11 s.
  for (int64_t t = 5100; t <= 11000; t += 100) at(t, t % 1000 == 0 ? std::initializer_list<mavlink_message_t>{heartbeat()}
                                                                   : std::initializer_list<mavlink_message_t>{});
  link_.intervals(&rounds);
  EXPECT_EQ(rounds, 3u);
}

TEST_F(GroundStationTest, ALostLinkEndsWithAnUnusablePoseAndIsRegainedWithNewRequests) {
  at(0, {heartbeat()});
  at(100, {position(100)});
  ASSERT_EQ(events_.poses.size(), 1u);
  for (int64_t t = 200; t < 3100; t += 100) at(t);
  EXPECT_EQ(events_.losses, 0);
  size_t before = 0;
  link_.intervals(&before);
  EXPECT_EQ(before, 2u);  // at the link's start, and at 3 s: no position since 0.1 s
  at(3100);  // 3.1 s without a heartbeat (timeout 3 s)
  EXPECT_EQ(events_.losses, 1);
  ASSERT_EQ(events_.poses.size(), 2u);
  EXPECT_EQ(events_.poses.back().link, Link::kLost);
  EXPECT_FALSE(events_.poses.back().usable);
  EXPECT_EQ(events_.poses.back().stamp_ns, kUtc0 + 3100 * kMs);
  at(4000, {heartbeat()});
  EXPECT_EQ(events_.ups, 2);
  EXPECT_EQ(events_.regained, 1);
  size_t rounds = 0;
  link_.intervals(&rounds);
  EXPECT_EQ(rounds, before + 1);
}

TEST_F(GroundStationTest, ARebootReRequestsTheStreamsAndTheAutopilotsHomeIsReportedOnce) {
  at(0, {heartbeat(), home_position(5.7)});
  ASSERT_TRUE(events_.home_from_config_m);
  EXPECT_NEAR(*events_.home_from_config_m, 5.7, 0.05);
  for (int64_t t = 100; t <= 900; t += 100) at(t, {position(static_cast<uint32_t>(600'000 + t))});
  at(950, {home_position(9)});  // reported once
  EXPECT_NEAR(*events_.home_from_config_m, 5.7, 0.05);
  size_t rounds = 0;
  link_.intervals(&rounds);
  EXPECT_EQ(rounds, 1u);
  at(1000, {heartbeat(), position(1200)});  // boot time back from 600.9 s to 1.2 s
  EXPECT_EQ(events_.reboots, 1);
  link_.intervals(&rounds);
  EXPECT_EQ(rounds, 2u);
}

}  // namespace
}  // namespace uavloc::mav
