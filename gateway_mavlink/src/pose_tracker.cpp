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
      autopilot_home_ = geo::Geodetic{h.latitude * 1e-7, h.longitude * 1e-7, h.altitude * 1e-3};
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
      p.usable = link_ == Link::kOk && (!gps_seen_ || fix_type_ >= GPS_FIX_TYPE_3D_FIX);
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
