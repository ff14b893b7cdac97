#pragma once
// Turns the autopilot's MAVLink messages into drone poses (ENU about HOME) and link state.
//
// Target selection: the first HEARTBEAT from an autopilot (autopilot != MAV_AUTOPILOT_INVALID and
// type not a GCS), or the configured sysid, is the drone; every other system on the link (a camera,
// a second GCS) is ignored and counted.
// Link state: LINK_UNKNOWN until the target's first heartbeat, then OK; LOST when no heartbeat for
// heartbeat_timeout; OK again on the next one.
// Usability: a pose is usable only when the link is OK, the GPS has a 3D fix (GPS_RAW_INT
// fix_type >= 3) and the ENU origin is known. Before any GPS_RAW_INT has been heard,
// GLOBAL_POSITION_INT (which autopilots only send with a position estimate) is trusted.
// HOME: the station config's HOME, or (home_from_autopilot) the autopilot's HOME_POSITION. The
// autopilot's HOME follows its latest HOME_POSITION while disarmed and is locked once armed (the
// mission's frame must not move under the measurements; later changes are counted, not applied).
// Until the first HOME_POSITION, poses are published as unusable, with ENU about the config's HOME.
// Time: stamps come from BootTimeMapper (TIMESYNC answers, SYSTEM_TIME, arrival bound).
// Not thread-safe: one link, one thread. Time comes from the arrival stamps passed in.
#include <cmath>
#include <cstdint>
#include <optional>

#include "uavloc/mavlink/geodesy.hpp"
#include "uavloc/mavlink/mavlink.hpp"
#include "uavloc/mavlink/time_map.hpp"

namespace uavloc::mav {

enum class Link { kUnknown, kOk, kLost };

struct Pose {
  int64_t stamp_ns = 0;  // autopilot measurement time on the station clock
  Eigen::Vector3d enu_m = Eigen::Vector3d::Zero();
  geo::Geodetic geodetic;
  double alt_rel_m = 0;
  Eigen::Vector3d vel_enu_mps = Eigen::Vector3d::Zero();
  uint8_t fix_type = 0;
  float h_acc_m = NAN;
  float v_acc_m = NAN;
  Link link = Link::kUnknown;
  bool usable = false;
  bool armed = false;
  uint32_t seq = 0;
};

struct TrackerStats {
  uint64_t heartbeats = 0;
  uint64_t positions = 0;
  uint64_t other_systems = 0;  // messages from systems that are not the target
  uint64_t home_positions = 0;
  uint64_t link_losses = 0;
  uint64_t home_changes_ignored = 0;  // autopilot HOME moved while armed (home_from_autopilot)
};

class PoseTracker {
 public:
  struct Params {
    uint8_t sysid = 0;  // 0: the first autopilot heard
    int64_t heartbeat_timeout_ns = 3'000'000'000;
    bool home_from_autopilot = false;
    // TIMESYNC answers whose ts1 is older than this are not ours (or too late to be useful).
    int64_t timesync_max_age_ns = 10'000'000'000;
  };

  PoseTracker(const geo::EnuFrame& home, Params p) : home_(home), params_(p) {}

  // Feeds one frame that arrived at arrival_ns; returns a pose for GLOBAL_POSITION_INT.
  std::optional<Pose> on_message(const mavlink_message_t& msg, int64_t arrival_ns);

  // Re-evaluates the link at now_ns; returns true when its state changed.
  bool update_link(int64_t now_ns);

  Link link() const { return link_; }
  std::optional<uint8_t> target() const { return target_; }
  bool armed() const { return armed_; }
  const std::optional<geo::Geodetic>& autopilot_home() const { return autopilot_home_; }
  const TrackerStats& stats() const { return stats_; }
  const BootTimeMapper& time_map() const { return time_; }
  // The ENU origin in use; false while home_from_autopilot waits for HOME_POSITION.
  bool home_known() const { return !params_.home_from_autopilot || autopilot_home_.has_value(); }
  const geo::EnuFrame& home() const { return home_; }

 private:
  geo::EnuFrame home_;
  Params params_;
  std::optional<uint8_t> target_;
  Link link_ = Link::kUnknown;
  int64_t last_heartbeat_ns_ = 0;
  bool armed_ = false;
  bool gps_seen_ = false;
  uint8_t fix_type_ = 0;
  float h_acc_m_ = NAN;
  float v_acc_m_ = NAN;
  uint32_t seq_ = 0;
  std::optional<geo::Geodetic> autopilot_home_;
  bool home_locked_ = false;
  BootTimeMapper time_;
  TrackerStats stats_;
};

}  // namespace uavloc::mav
