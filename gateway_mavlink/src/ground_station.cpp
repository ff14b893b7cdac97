#include "uavloc/mavlink/ground_station.hpp"

#include <algorithm>

namespace uavloc::mav {

GroundStation::GroundStation(const geo::EnuFrame& home, Params p, std::shared_ptr<Signing> signing, Send send,
                             GroundStationListener& listener)
    : home_(home),
      params_(p),
      signing_(std::move(signing)),
      send_(std::move(send)),
      listener_(listener),
      decoder_(signing_),
      tracker_(home, p.tracker) {
  if (signing_) signing_->attach(tx_);
}

void GroundStation::on_read(const uint8_t* data, size_t n, int64_t utc_ns, int64_t mono_ns) {
  if (signing_) signing_->advance_clock(utc_ns);
  if (n > 0) {
    const auto frame = [&](const mavlink_message_t& m) { on_frame(m, utc_ns); };
    const auto reject = [&](SigningReject why, const mavlink_message_t& m) { listener_.on_rejected(why, m); };
    // One read is one datagram on UDP: a frame never spans two there.
    if (params_.datagrams) {
      decoder_.feed_datagram(data, n, frame, reject);
    } else {
      decoder_.feed(data, n, frame, reject);
    }
    if (decoder_.stats().unsigned_accepted > 0 && !unsigned_reported_) {
      unsigned_reported_ = true;
      listener_.on_unsigned_accepted();
    }
  }
  if (tracker_.update_link(utc_ns) && tracker_.link() == Link::kLost) {
    listener_.on_link_lost();
    if (last_) {
      Pose lost = *last_;
      lost.stamp_ns = utc_ns;
      lost.link = Link::kLost;
      lost.usable = false;
      last_ = lost;
      listener_.on_pose(lost);
    }
  }
  if (!next_heartbeat_mono_ns_ || mono_ns >= *next_heartbeat_mono_ns_) {
    send_heartbeat();
    if (tracker_.target()) send_timesync(utc_ns);
    if (tracker_.link() == Link::kOk &&
        utc_ns - std::max(last_position_ns_, last_request_ns_) > params_.rerequest_after_ns)
      request_streams(utc_ns);
    next_heartbeat_mono_ns_ =
        std::max(next_heartbeat_mono_ns_.value_or(mono_ns) + params_.heartbeat_period_ns, mono_ns);
  }
  if (tracker_.time_map().source() != source_) {
    source_ = tracker_.time_map().source();
    listener_.on_time_source(source_, tracker_.time_map().offset_ns());
  }
  if (tracker_.time_map().reboots() != reboots_) {
    reboots_ = tracker_.time_map().reboots();
    listener_.on_reboot();
    if (tracker_.target()) request_streams(utc_ns);
  }
}

void GroundStation::on_frame(const mavlink_message_t& m, int64_t utc_ns) {
  const Link before = tracker_.link();
  const auto pose = tracker_.on_message(m, utc_ns);
  if (tracker_.link() == Link::kOk && before != Link::kOk) {
    listener_.on_link_up(*tracker_.target(), before == Link::kLost);
    request_streams(utc_ns);
  }
  if (m.msgid == MAVLINK_MSG_ID_HOME_POSITION && tracker_.autopilot_home() && !home_checked_) {
    home_checked_ = true;
    listener_.on_autopilot_home(*tracker_.autopilot_home(), home_.to_enu(*tracker_.autopilot_home()).head<2>().norm());
  }
  if (pose) {
    last_position_ns_ = utc_ns;
    last_ = *pose;
    listener_.on_pose(*pose);
  }
}

void GroundStation::send(mavlink_message_t& m) {
  uint8_t buf[MAVLINK_MAX_PACKET_LEN];
  const uint16_t n = mavlink_msg_to_send_buffer(buf, &m);
  send_(buf, n);
}

void GroundStation::send_heartbeat() {
  mavlink_message_t m;
  mavlink_msg_heartbeat_pack_status(kGcsSysid, kGcsCompid, &tx_, &m, MAV_TYPE_GCS, MAV_AUTOPILOT_INVALID, 0, 0,
                                    MAV_STATE_ACTIVE);
  send(m);
}

// TIMESYNC request: tc1 = 0, ts1 = our UTC (ns); ArduPilot and PX4 answer with tc1 = their boot
// time (ns) and our ts1, which the tracker turns into a round-trip offset sample.
void GroundStation::send_timesync(int64_t utc_ns) {
  mavlink_message_t m;
  mavlink_msg_timesync_pack_status(kGcsSysid, kGcsCompid, &tx_, &m, 0, utc_ns);
  send(m);
}

void GroundStation::request_streams(int64_t utc_ns) {
  struct Want {
    uint32_t msgid;
    float interval_us;
  };
  for (const Want w : {Want{MAVLINK_MSG_ID_GLOBAL_POSITION_INT, 100000.f}, Want{MAVLINK_MSG_ID_GPS_RAW_INT, 100000.f},
                       Want{MAVLINK_MSG_ID_HOME_POSITION, 1000000.f}, Want{MAVLINK_MSG_ID_SYSTEM_TIME, 1000000.f}}) {
    mavlink_message_t m;
    mavlink_msg_command_long_pack_status(kGcsSysid, kGcsCompid, &tx_, &m, *tracker_.target(), 1,
                                         MAV_CMD_SET_MESSAGE_INTERVAL, 0, static_cast<float>(w.msgid), w.interval_us,
                                         0, 0, 0, 0, 0);
    send(m);
  }
  ++requests_sent_;
  last_request_ns_ = utc_ns;
}

}  // namespace uavloc::mav
