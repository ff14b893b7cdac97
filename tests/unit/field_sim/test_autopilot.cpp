// The simulated autopilot's frames decode to what was put in (our decoder and the generated library).
#include <gtest/gtest.h>

#include "uavloc/mavlink/pose_tracker.hpp"
#include "uavloc/sim/autopilot.hpp"

namespace uavloc::sim {
namespace {

TEST(SimAutopilot, FramesRoundTripThroughTheGatewaysTracker) {
  const geo::Geodetic home{43.1107, 12.3892, 300};
  const geo::EnuFrame f(home);
  SimAutopilot ap;
  mav::FrameDecoder dec;
  mav::PoseTracker tracker(f, {});
  std::vector<mav::Pose> poses;
  auto feed = [&](const SimAutopilot::Frame& fr, int64_t t) {
    dec.feed(fr.data(), fr.size(), [&](const mavlink_message_t& m) {
      if (auto p = tracker.on_message(m, t)) poses.push_back(*p);
    });
  };
  const Eigen::Vector3d enu(42.5, -17.25, 21.0);
  feed(ap.heartbeat(true), 1'000'000'000);
  feed(ap.home_position(home), 1'000'000'000);
  feed(ap.gps_raw(1000, f.to_geodetic(enu), GPS_FIX_TYPE_3D_FIX, 0.8, 0.15), 1'000'000'000);
  feed(ap.global_position(1000, f.to_geodetic(enu), enu.z(), Eigen::Vector3d(10, 0, 0)), 1'000'000'000);
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_LT((poses[0].enu_m - enu).norm(), 0.015);  // 1e-7 deg and 1 mm quantisation
  EXPECT_NEAR(poses[0].vel_enu_mps.x(), 10, 1e-9);
  EXPECT_TRUE(poses[0].armed);
  EXPECT_TRUE(poses[0].usable);
  ASSERT_TRUE(tracker.autopilot_home());
  EXPECT_NEAR(tracker.autopilot_home()->lat_deg, home.lat_deg, 1e-7);
  EXPECT_EQ(dec.stats().crc_errors, 0u);
}

TEST(SimAutopilot, AcknowledgesMessageIntervalRequests) {
  SimAutopilot ap;
  mavlink_message_t m;
  mavlink_msg_heartbeat_pack_chan(255, 190, MAVLINK_COMM_3, &m, MAV_TYPE_GCS, MAV_AUTOPILOT_INVALID, 0, 0, 0);
  uint8_t buf[MAVLINK_MAX_PACKET_LEN];
  uint16_t n = mavlink_msg_to_send_buffer(buf, &m);
  EXPECT_TRUE(ap.receive(buf, n).empty());
  EXPECT_TRUE(ap.gcs_seen());
  mavlink_msg_command_long_pack_chan(255, 190, MAVLINK_COMM_3, &m, 1, 1, MAV_CMD_SET_MESSAGE_INTERVAL, 0,
                                     MAVLINK_MSG_ID_GLOBAL_POSITION_INT, 100000, 0, 0, 0, 0, 0);
  n = mavlink_msg_to_send_buffer(buf, &m);
  const auto replies = ap.receive(buf, n);
  ASSERT_EQ(replies.size(), 1u);
  mav::FrameDecoder dec;
  int acks = 0;
  dec.feed(replies[0].data(), replies[0].size(), [&](const mavlink_message_t& r) {
    ASSERT_EQ(r.msgid, static_cast<uint32_t>(MAVLINK_MSG_ID_COMMAND_ACK));
    EXPECT_EQ(mavlink_msg_command_ack_get_result(&r), MAV_RESULT_ACCEPTED);
    ++acks;
  });
  EXPECT_EQ(acks, 1);
  EXPECT_EQ(ap.interval_requests(), 1u);
}

// --signing-key: every frame the simulated autopilot sends is signed, so a gateway requiring
// signatures with the same key takes them and one with another key takes none.
TEST(SimAutopilot, SignsEveryFrameWithItsKey) {
  mav::SigningKey k{}, other{};
  for (size_t i = 0; i < k.size(); ++i) {
    k[i] = static_cast<uint8_t>(i + 1);
    other[i] = static_cast<uint8_t>(i + 2);
  }
  const int64_t now = 1'766'400'000'000'000'000;
  SimAutopilot ap(1, MAV_COMP_ID_AUTOPILOT1, std::make_shared<mav::Signing>(k, 0, false, now));
  const geo::Geodetic home{43.1107, 12.3892, 300};
  const std::vector<SimAutopilot::Frame> frames{ap.heartbeat(true), ap.home_position(home), ap.system_time(1000),
                                                ap.gps_raw(1000, home, GPS_FIX_TYPE_3D_FIX, 1, 1),
                                                ap.global_position(1000, home, 0, Eigen::Vector3d::Zero())};
  for (const auto& [key, want] : {std::pair{k, frames.size()}, std::pair{other, size_t{0}}}) {
    mav::FrameDecoder gw(std::make_shared<mav::Signing>(key, 0, /*require_signed=*/true, now));
    size_t n = 0;
    for (const auto& f : frames) gw.feed(f.data(), f.size(), [&](const mavlink_message_t&) { ++n; });
    EXPECT_EQ(n, want);
    EXPECT_EQ(gw.stats().signed_frames, want);
    EXPECT_EQ(gw.stats().bad_signature, frames.size() - want);
    EXPECT_EQ(gw.stats().unsigned_rejected, 0u);
  }
}

}  // namespace
}  // namespace uavloc::sim
