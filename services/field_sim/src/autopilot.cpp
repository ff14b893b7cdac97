#include "uavloc/sim/autopilot.hpp"

#include <chrono>
#include <cmath>

namespace uavloc::sim {
namespace {
int32_t e7(double deg) { return static_cast<int32_t>(std::llround(deg * 1e7)); }
int32_t mm(double m) { return static_cast<int32_t>(std::llround(m * 1e3)); }
int16_t cms(double mps) { return static_cast<int16_t>(std::lround(mps * 100)); }
}  // namespace

SimAutopilot::SimAutopilot(uint8_t sysid, uint8_t compid, std::shared_ptr<mav::Signing> signing)
    : sysid_(sysid), compid_(compid), signing_(std::move(signing)), decoder_(signing_) {
  if (signing_) signing_->attach(tx_);
  const auto boot = std::chrono::steady_clock::now();
  boot_ns_ = [boot] {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - boot).count();
  };
}

mavlink_status_t* SimAutopilot::tx() {
  if (signing_) {
    signing_->advance_clock(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                std::chrono::system_clock::now().time_since_epoch())
                                .count());
  }
  return &tx_;
}

SimAutopilot::Frame SimAutopilot::finish(mavlink_message_t& m) {
  Frame f(MAVLINK_MAX_PACKET_LEN);
  f.resize(mavlink_msg_to_send_buffer(f.data(), &m));
  return f;
}

SimAutopilot::Frame SimAutopilot::heartbeat(bool armed) {
  mavlink_message_t m;
  const uint8_t base = MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (armed ? MAV_MODE_FLAG_SAFETY_ARMED : 0);
  // custom_mode 3 = ArduCopter AUTO
  mavlink_msg_heartbeat_pack_status(sysid_, compid_, tx(), &m, MAV_TYPE_QUADROTOR, MAV_AUTOPILOT_ARDUPILOTMEGA,
                                  base, 3, armed ? MAV_STATE_ACTIVE : MAV_STATE_STANDBY);
  return finish(m);
}

SimAutopilot::Frame SimAutopilot::global_position(uint32_t boot_ms, const geo::Geodetic& g, double alt_rel_m,
                                                  const Eigen::Vector3d& v) {
  mavlink_message_t m;
  double hdg = std::atan2(v.x(), v.y()) * 180.0 / M_PI;  // from north, clockwise
  if (hdg < 0) hdg += 360;
  const uint16_t hdg_cdeg = v.head<2>().norm() > 0.1 ? static_cast<uint16_t>(std::lround(hdg * 100)) % 36000 : UINT16_MAX;
  mavlink_msg_global_position_int_pack_status(sysid_, compid_, tx(), &m, boot_ms, e7(g.lat_deg), e7(g.lon_deg),
                                            mm(g.alt_m), mm(alt_rel_m), cms(v.y()), cms(v.x()), cms(-v.z()),
                                            hdg_cdeg);
  return finish(m);
}

SimAutopilot::Frame SimAutopilot::gps_raw(uint64_t boot_us, const geo::Geodetic& g, uint8_t fix_type,
                                          double h_acc_m, double v_acc_m) {
  mavlink_message_t m;
  mavlink_msg_gps_raw_int_pack_status(sysid_, compid_, tx(), &m, boot_us, fix_type, e7(g.lat_deg), e7(g.lon_deg),
                                    mm(g.alt_m), 80 /*HDOP*100*/, 120, UINT16_MAX, UINT16_MAX, 14, mm(g.alt_m),
                                    static_cast<uint32_t>(h_acc_m * 1e3), static_cast<uint32_t>(v_acc_m * 1e3),
                                    0, 0, 0);
  return finish(m);
}

SimAutopilot::Frame SimAutopilot::home_position(const geo::Geodetic& home) {
  mavlink_message_t m;
  const float q[4] = {1, 0, 0, 0};
  mavlink_msg_home_position_pack_status(sysid_, compid_, tx(), &m, e7(home.lat_deg), e7(home.lon_deg), mm(home.alt_m),
                                      0, 0, 0, q, 0, 0, 0, 0);
  return finish(m);
}

SimAutopilot::Frame SimAutopilot::system_time(uint32_t boot_ms) {
  const auto unix_us = std::chrono::duration_cast<std::chrono::microseconds>(
                           std::chrono::system_clock::now().time_since_epoch())
                           .count();
  return system_time(boot_ms, static_cast<uint64_t>(unix_us));
}

SimAutopilot::Frame SimAutopilot::system_time(uint32_t boot_ms, uint64_t time_unix_us) {
  mavlink_message_t m;
  mavlink_msg_system_time_pack_status(sysid_, compid_, tx(), &m, time_unix_us, boot_ms);
  return finish(m);
}

SimAutopilot::Frame SimAutopilot::timesync(int64_t tc1, int64_t ts1) {
  mavlink_message_t m;
  mavlink_msg_timesync_pack_status(sysid_, compid_, tx(), &m, tc1, ts1);
  return finish(m);
}

std::vector<SimAutopilot::Frame> SimAutopilot::receive(const uint8_t* data, size_t n) {
  std::vector<Frame> replies;
  decoder_.feed(data, n, [&](const mavlink_message_t& msg) {
    if (msg.msgid == MAVLINK_MSG_ID_HEARTBEAT) {
      mavlink_heartbeat_t hb;
      mavlink_msg_heartbeat_decode(&msg, &hb);
      if (hb.type == MAV_TYPE_GCS) ++gcs_heartbeats_;
    } else if (msg.msgid == MAVLINK_MSG_ID_TIMESYNC) {
      mavlink_timesync_t ts;
      mavlink_msg_timesync_decode(&msg, &ts);
      if (ts.tc1 == 0) {  // a request (tc1 != 0 is an answer to someone else's request)
        replies.push_back(timesync(boot_ns(), ts.ts1));
        ++timesync_answers_;
      }
    } else if (msg.msgid == MAVLINK_MSG_ID_COMMAND_LONG) {
      mavlink_command_long_t c;
      mavlink_msg_command_long_decode(&msg, &c);
      if (c.target_system != sysid_) return;
      const bool known = c.command == MAV_CMD_SET_MESSAGE_INTERVAL;
      if (known) ++interval_requests_;
      mavlink_message_t ack;
      mavlink_msg_command_ack_pack_status(sysid_, compid_, tx(), &ack, c.command,
                                        known ? MAV_RESULT_ACCEPTED : MAV_RESULT_UNSUPPORTED, 0, 0, msg.sysid,
                                        msg.compid);
      replies.push_back(finish(ack));
    }
  });
  return replies;
}

}  // namespace uavloc::sim
