#include <gtest/gtest.h>

#include "uavloc/mavlink/pose_tracker.hpp"

namespace uavloc::mav {
namespace {

const geo::Geodetic kHome{43.1107, 12.3892, 300.0};
constexpr int64_t kSec = 1'000'000'000;

mavlink_message_t heartbeat(uint8_t sysid, uint8_t type, uint8_t autopilot, bool armed) {
  mavlink_message_t m;
  mavlink_msg_heartbeat_pack_chan(sysid, 1, MAVLINK_COMM_3, &m, type, autopilot,
                                  armed ? MAV_MODE_FLAG_SAFETY_ARMED : 0, 0, MAV_STATE_ACTIVE);
  return m;
}

mavlink_message_t position(uint8_t sysid, uint32_t boot_ms, const Eigen::Vector3d& enu) {
  const geo::EnuFrame f(kHome);
  const auto g = f.to_geodetic(enu);
  mavlink_message_t m;
  mavlink_msg_global_position_int_pack_chan(sysid, 1, MAVLINK_COMM_3, &m, boot_ms,
                                            static_cast<int32_t>(std::llround(g.lat_deg * 1e7)),
                                            static_cast<int32_t>(std::llround(g.lon_deg * 1e7)),
                                            static_cast<int32_t>(std::llround(g.alt_m * 1e3)),
                                            static_cast<int32_t>(std::llround(enu.z() * 1e3)), 100, 200, -50, 0);
  return m;
}

mavlink_message_t gps(uint8_t sysid, uint8_t fix) {
  mavlink_message_t m;
  mavlink_msg_gps_raw_int_pack_chan(sysid, 1, MAVLINK_COMM_3, &m, 0, fix, 0, 0, 0, 100, 100, 0, 0, 10, 0, 800, 1500,
                                    0, 0, 0);
  return m;
}

TEST(PoseTracker, FollowsTheFirstAutopilotAndIgnoresOthers) {
  PoseTracker t(geo::EnuFrame(kHome), {});
  const int64_t t0 = 100 * kSec;
  // A GCS and a camera first: not the drone.
  EXPECT_FALSE(t.on_message(heartbeat(255, MAV_TYPE_GCS, MAV_AUTOPILOT_INVALID, false), t0));
  EXPECT_FALSE(t.on_message(heartbeat(42, MAV_TYPE_CAMERA, MAV_AUTOPILOT_INVALID, false), t0));
  EXPECT_FALSE(t.target());
  t.on_message(heartbeat(1, MAV_TYPE_QUADROTOR, MAV_AUTOPILOT_ARDUPILOTMEGA, true), t0);
  ASSERT_EQ(t.target(), 1);
  EXPECT_EQ(t.link(), Link::kOk);
  EXPECT_TRUE(t.armed());
  EXPECT_FALSE(t.on_message(position(2, 1000, {5, 5, 5}), t0));  // another system
  auto p = t.on_message(position(1, 1000, {30.0, -26.0, 21.0}), t0 + 5'000'000);
  ASSERT_TRUE(p);
  EXPECT_NEAR((p->enu_m - Eigen::Vector3d(30, -26, 21)).norm(), 0, 0.02);  // 1e-7 deg, 1 mm quantisation
  EXPECT_NEAR(p->alt_rel_m, 21.0, 1e-3);
  EXPECT_NEAR(p->vel_enu_mps.x(), 2.0, 1e-9);   // vy (east) = 200 cm/s
  EXPECT_NEAR(p->vel_enu_mps.y(), 1.0, 1e-9);   // vx (north) = 100 cm/s
  EXPECT_NEAR(p->vel_enu_mps.z(), 0.5, 1e-9);   // vz (down) = -50 cm/s
  EXPECT_TRUE(p->usable);
  EXPECT_TRUE(p->armed);
  EXPECT_EQ(t.stats().other_systems, 3u);
}

TEST(PoseTracker, ConfiguredSysidWins) {
  PoseTracker t(geo::EnuFrame(kHome), {.sysid = 7});
  t.on_message(heartbeat(1, MAV_TYPE_QUADROTOR, MAV_AUTOPILOT_ARDUPILOTMEGA, false), kSec);
  EXPECT_FALSE(t.target());
  t.on_message(heartbeat(7, MAV_TYPE_QUADROTOR, MAV_AUTOPILOT_PX4, false), kSec);
  EXPECT_EQ(t.target(), 7);
}

TEST(PoseTracker, NoFixMeansUnusable) {
  PoseTracker t(geo::EnuFrame(kHome), {});
  t.on_message(heartbeat(1, MAV_TYPE_QUADROTOR, MAV_AUTOPILOT_ARDUPILOTMEGA, false), kSec);
  t.on_message(gps(1, GPS_FIX_TYPE_NO_FIX), kSec);
  const auto p = t.on_message(position(1, 10, {0, 0, 0}), kSec);
  ASSERT_TRUE(p.has_value());
  EXPECT_FALSE(p->usable);
  EXPECT_EQ(p->fix_type, GPS_FIX_TYPE_NO_FIX);
  t.on_message(gps(1, GPS_FIX_TYPE_3D_FIX), kSec);
  const auto q = t.on_message(position(1, 20, {0, 0, 0}), kSec);
  ASSERT_TRUE(q.has_value());
  EXPECT_TRUE(q->usable);
  EXPECT_FLOAT_EQ(q->h_acc_m, 0.8f);
  EXPECT_FLOAT_EQ(q->v_acc_m, 1.5f);
}

TEST(PoseTracker, LinkLostAfterHeartbeatTimeoutAndRegained) {
  PoseTracker t(geo::EnuFrame(kHome), {.sysid = 0, .heartbeat_timeout_ns = 3 * kSec});
  t.on_message(heartbeat(1, MAV_TYPE_QUADROTOR, MAV_AUTOPILOT_ARDUPILOTMEGA, false), 10 * kSec);
  EXPECT_FALSE(t.update_link(12 * kSec));
  EXPECT_EQ(t.link(), Link::kOk);
  EXPECT_TRUE(t.update_link(13 * kSec + 1));
  EXPECT_EQ(t.link(), Link::kLost);
  auto p = t.on_message(position(1, 4000, {1, 1, 1}), 14 * kSec);
  ASSERT_TRUE(p);
  EXPECT_FALSE(p->usable);
  EXPECT_EQ(p->link, Link::kLost);
  t.on_message(heartbeat(1, MAV_TYPE_QUADROTOR, MAV_AUTOPILOT_ARDUPILOTMEGA, false), 15 * kSec);
  EXPECT_EQ(t.link(), Link::kOk);
  EXPECT_EQ(t.stats().link_losses, 1u);
}

TEST(BootTime, StampIsMeasurementTimeAndSurvivesAReboot) {
  BootTimeMapper m;
  const int64_t offset = 1'700'000'000 * kSec;
  // Delays 30, 5, 12 ms: the 5 ms sample fixes the offset; later stamps are measurement times + 5 ms at most.
  EXPECT_EQ(m.map(1 * kSec, offset + 1 * kSec + 30'000'000), offset + 1 * kSec + 30'000'000);
  EXPECT_EQ(m.map(2 * kSec, offset + 2 * kSec + 5'000'000), offset + 2 * kSec + 5'000'000);
  EXPECT_EQ(m.map(3 * kSec, offset + 3 * kSec + 12'000'000), offset + 3 * kSec + 5'000'000);
  EXPECT_EQ(m.reboots(), 0u);
  // Autopilot reboots: boot time restarts near zero, station time goes on.
  const int64_t later = offset + 100 * kSec;
  EXPECT_EQ(m.map(kSec / 2, later + 2'000'000), later + 2'000'000);
  EXPECT_EQ(m.reboots(), 1u);
  EXPECT_EQ(m.map(kSec, later + kSec / 2 + 9'000'000), later + kSec / 2 + 2'000'000);
}

mavlink_message_t home_position(uint8_t sysid, const geo::Geodetic& h) {
  mavlink_message_t m;
  const float q[4] = {1, 0, 0, 0};
  mavlink_msg_home_position_pack_chan(sysid, 1, MAVLINK_COMM_3, &m, static_cast<int32_t>(std::llround(h.lat_deg * 1e7)),
                                      static_cast<int32_t>(std::llround(h.lon_deg * 1e7)),
                                      static_cast<int32_t>(std::llround(h.alt_m * 1e3)), 0, 0, 0, q, 0, 0, 0, 0);
  return m;
}

TEST(PoseTracker, HomeFromTheAutopilotFollowsItUntilArmedThenLocks) {
  PoseTracker::Params prm;
  prm.home_from_autopilot = true;
  PoseTracker t(geo::EnuFrame(kHome), prm);
  const int64_t t0 = 100 * kSec;
  t.on_message(heartbeat(1, MAV_TYPE_QUADROTOR, MAV_AUTOPILOT_ARDUPILOTMEGA, false), t0);
  // No HOME_POSITION yet: published, but never as usable.
  auto p = t.on_message(position(1, 1000, {10, 0, 5}), t0);
  ASSERT_TRUE(p);
  EXPECT_FALSE(p->usable);
  EXPECT_FALSE(t.home_known());
  // The autopilot's HOME is 10 m east of the config's (position() builds geodetic about kHome).
  const geo::Geodetic ap_home = geo::EnuFrame(kHome).to_geodetic({10, 0, 0});
  t.on_message(home_position(1, ap_home), t0);
  EXPECT_TRUE(t.home_known());
  p = t.on_message(position(1, 1100, {10, 0, 5}), t0 + kSec / 10);
  ASSERT_TRUE(p);
  EXPECT_TRUE(p->usable);
  EXPECT_NEAR((p->enu_m - Eigen::Vector3d(0, 0, 5)).norm(), 0, 0.02);
  // Re-homed while disarmed (ArduPilot re-homes at arming): followed.
  const geo::Geodetic ap_home2 = geo::EnuFrame(kHome).to_geodetic({20, 0, 0});
  t.on_message(home_position(1, ap_home2), t0 + kSec / 5);
  p = t.on_message(position(1, 1300, {10, 0, 5}), t0 + kSec / 5);
  EXPECT_NEAR((p->enu_m - Eigen::Vector3d(-10, 0, 5)).norm(), 0, 0.02);
  // Armed: the frame is locked, a new HOME is counted and ignored.
  t.on_message(heartbeat(1, MAV_TYPE_QUADROTOR, MAV_AUTOPILOT_ARDUPILOTMEGA, true), t0 + kSec);
  t.on_message(home_position(1, ap_home), t0 + kSec);
  p = t.on_message(position(1, 2000, {10, 0, 5}), t0 + kSec);
  EXPECT_NEAR((p->enu_m - Eigen::Vector3d(-10, 0, 5)).norm(), 0, 0.02);
  EXPECT_EQ(t.stats().home_changes_ignored, 1u);
}

TEST(PoseTracker, StampsFromSystemTimeAndTimesyncOfTheTargetOnly) {
  PoseTracker t(geo::EnuFrame(kHome), {});
  const int64_t boot_utc = 1'765'000'000 * kSec;
  t.on_message(heartbeat(1, MAV_TYPE_QUADROTOR, MAV_AUTOPILOT_ARDUPILOTMEGA, true), boot_utc + 5 * kSec);
  mavlink_message_t st;
  mavlink_msg_system_time_pack_chan(1, 1, MAVLINK_COMM_3, &st, static_cast<uint64_t>((boot_utc + 5 * kSec) / 1000), 5000);
  t.on_message(st, boot_utc + 5 * kSec + 40'000'000);
  EXPECT_EQ(t.time_map().source(), TimeSource::kSystemTime);
  auto p = t.on_message(position(1, 5200, {1, 2, 3}), boot_utc + 5200'000'000 + 70'000'000);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->stamp_ns, boot_utc + 5200'000'000);
  // A TIMESYNC answer from another system is not ours to use.
  mavlink_message_t ts;
  const int64_t sent = boot_utc + 6 * kSec;
  mavlink_msg_timesync_pack_chan(7, 1, MAVLINK_COMM_3, &ts, 6 * kSec + 1'000'000, sent);
  t.on_message(ts, sent + 2'000'000);
  EXPECT_EQ(t.time_map().source(), TimeSource::kSystemTime);
  mavlink_msg_timesync_pack_chan(1, 1, MAVLINK_COMM_3, &ts, 6 * kSec + 1'000'000, sent);
  t.on_message(ts, sent + 2'000'000);
  EXPECT_EQ(t.time_map().source(), TimeSource::kTimesync);
  EXPECT_EQ(t.time_map().offset_ns(), boot_utc);
}

}  // namespace
}  // namespace uavloc::mav
