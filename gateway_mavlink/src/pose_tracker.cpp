#include "uavloc/mavlink/pose_tracker.hpp"

namespace uavloc::mav {
namespace {

bool is_autopilot(const mavlink_heartbeat_t& hb) {
  return hb.autopilot != MAV_AUTOPILOT_INVALID && hb.type != MAV_TYPE_GCS &&
         hb.type != MAV_TYPE_ONBOARD_CONTROLLER && hb.type != MAV_TYPE_CAMERA &&
         hb.type != MAV_TYPE_GIMBAL;
}

}  // namespace

std::optional<Pose> PoseTracker::on_message(const mavlink_message_t& msg, int64_t arrival_ns) {
  if (msg.msgid == MAVLINK_MSG_ID_HEARTBEAT) {
    mavlink_heartbeat_t hb;
    mavlink_msg_heartbeat_decode(&msg, &hb);
    if (!target_) {
      const bool wanted = params_.sysid ? msg.sysid == params_.sysid : is_autopilot(hb);
      if (wanted) target_ = msg.sysid;
    }
    if (target_ && msg.sysid == *target_ && is_autopilot(hb)) {
      ++stats_.heartbeats;
      last_heartbeat_ns_ = arrival_ns;
      link_ = Link::kOk;
      armed_ = (hb.base_mode & MAV_MODE_FLAG_SAFETY_ARMED) != 0;
      if (armed_ && autopilot_home_) home_locked_ = true;
    } else if (!target_ || msg.sysid != *target_) {
      ++stats_.other_systems;
    }
    return std::nullopt;
  }
  if (!target_ || msg.sysid != *target_) {
    ++stats_.other_systems;
    return std::nullopt;
  }
  switch (msg.msgid) {
    case MAVLINK_MSG_ID_GPS_RAW_INT: {
      mavlink_gps_raw_int_t g;
      mavlink_msg_gps_raw_int_decode(&msg, &g);
      gps_seen_ = true;
      fix_type_ = g.fix_type;
      // h_acc/v_acc (mm) are MAVLink 2 extensions; 0 means unknown. eph/epv are DOPs, not metres.
      h_acc_m_ = g.h_acc ? static_cast<float>(g.h_acc) * 1e-3f : NAN;
      v_acc_m_ = g.v_acc ? static_cast<float>(g.v_acc) * 1e-3f : NAN;
      return std::nullopt;
    }
    case MAVLINK_MSG_ID_HOME_POSITION: {
      mavlink_home_position_t h;
      mavlink_msg_home_position_decode(&msg, &h);
      ++stats_.home_positions;
      const geo::Geodetic home{h.latitude * 1e-7, h.longitude * 1e-7, h.altitude * 1e-3};
      if (params_.home_from_autopilot) {
        if (home_locked_) {
          const Eigen::Vector3d d = home_.to_enu(home);
          if (d.norm() > 0.01) ++stats_.home_changes_ignored;
          return std::nullopt;
        }
        home_ = geo::EnuFrame(home);
        if (armed_) home_locked_ = true;
      }
      autopilot_home_ = home;
      return std::nullopt;
    }
    case MAVLINK_MSG_ID_SYSTEM_TIME: {
      mavlink_system_time_t st;
      mavlink_msg_system_time_decode(&msg, &st);
      time_.on_system_time(st.time_unix_usec, st.time_boot_ms, arrival_ns);
      return std::nullopt;
    }
    case MAVLINK_MSG_ID_TIMESYNC: {
      mavlink_timesync_t ts;
      mavlink_msg_timesync_decode(&msg, &ts);
      // An answer to one of our requests: tc1 is the autopilot's boot time (ns), ts1 our send time.
      if (ts.tc1 > 0 && ts.ts1 <= arrival_ns && ts.ts1 > arrival_ns - params_.timesync_max_age_ns) {
        time_.on_timesync(ts.ts1, ts.tc1, arrival_ns);
      }
      return std::nullopt;
    }
    case MAVLINK_MSG_ID_GLOBAL_POSITION_INT: {
      mavlink_global_position_int_t g;
      mavlink_msg_global_position_int_decode(&msg, &g);
      ++stats_.positions;
      Pose p;
      p.stamp_ns = time_.map(static_cast<int64_t>(g.time_boot_ms) * 1'000'000, arrival_ns);
      p.geodetic = geo::Geodetic{g.lat * 1e-7, g.lon * 1e-7, g.alt * 1e-3};
      p.enu_m = home_.to_enu(p.geodetic);
      p.alt_rel_m = g.relative_alt * 1e-3;
      // MAVLink velocities are NED cm/s.
      p.vel_enu_mps = Eigen::Vector3d(g.vy, g.vx, -g.vz) * 1e-2;
      p.fix_type = gps_seen_ ? fix_type_ : 0;
      p.h_acc_m = h_acc_m_;
      p.v_acc_m = v_acc_m_;
      p.link = link_;
      p.armed = armed_;
      p.usable = link_ == Link::kOk && (!gps_seen_ || fix_type_ >= GPS_FIX_TYPE_3D_FIX) && home_known();
      p.seq = seq_++;
      return p;
    }
    default:
      return std::nullopt;
  }
}

bool PoseTracker::update_link(int64_t now_ns) {
  if (link_ == Link::kOk && now_ns - last_heartbeat_ns_ > params_.heartbeat_timeout_ns) {
    link_ = Link::kLost;
    ++stats_.link_losses;
    return true;
  }
  return false;
}

}  // namespace uavloc::mav
