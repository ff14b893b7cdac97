#pragma once
// The simulated autopilot's side of the MAVLink link: builds the frames an ArduPilot copter sends
// (HEARTBEAT, GLOBAL_POSITION_INT, GPS_RAW_INT, HOME_POSITION, SYSTEM_TIME) with the
// mavgen-generated library, and reads what the ground station sends (its HEARTBEAT,
// SET_MESSAGE_INTERVAL requests, which it acknowledges with COMMAND_ACK, and TIMESYNC requests,
// which it answers as ArduPilot does: tc1 = its time since boot in ns, ts1 echoed).
// Boot time: the steady clock at construction (construct it together with the caller's own boot
// stamp, so time_boot_ms in its frames and tc1 in its TIMESYNC answers share one timebase), or the
// clock given to set_boot_clock(). With a Signing every frame is signed (MAVLink 2 signing, its
// clock the system clock's UTC) and the ground station's signed frames are verified (unsigned ones
// accepted). Not thread-safe.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "uavloc/mavlink/decoder.hpp"
#include "uavloc/mavlink/geodesy.hpp"
#include "uavloc/mavlink/signing.hpp"

namespace uavloc::sim {

class SimAutopilot {
 public:
  using Frame = std::vector<uint8_t>;
  explicit SimAutopilot(uint8_t sysid = 1, uint8_t compid = MAV_COMP_ID_AUTOPILOT1,
                        std::shared_ptr<mav::Signing> signing = nullptr);

  Frame heartbeat(bool armed) ;
  Frame global_position(uint32_t boot_ms, const geo::Geodetic& g, double alt_rel_m,
                        const Eigen::Vector3d& vel_enu_mps);
  Frame gps_raw(uint64_t boot_us, const geo::Geodetic& g, uint8_t fix_type, double h_acc_m, double v_acc_m);
  Frame home_position(const geo::Geodetic& home);
  // SYSTEM_TIME: time_boot_ms and the autopilot's GPS-disciplined UTC (here: the system clock).
  Frame system_time(uint32_t boot_ms);
  Frame system_time(uint32_t boot_ms, uint64_t time_unix_us);
  Frame timesync(int64_t tc1, int64_t ts1);

  // Time since boot in ns used for TIMESYNC answers.
  void set_boot_clock(std::function<int64_t()> boot_ns) { boot_ns_ = std::move(boot_ns); }
  int64_t boot_ns() const { return boot_ns_(); }

  // Feeds bytes from the ground station; replies (COMMAND_ACK) are returned for sending.
  std::vector<Frame> receive(const uint8_t* data, size_t n);
  bool gcs_seen() const { return gcs_heartbeats_ > 0; }
  uint32_t interval_requests() const { return interval_requests_; }
  uint32_t timesync_answers() const { return timesync_answers_; }

 private:
  Frame finish(mavlink_message_t& m);
  mavlink_status_t* tx();  // the status to pack with (signing clock advanced)
  uint8_t sysid_, compid_;
  std::shared_ptr<mav::Signing> signing_;  // null: unsigned
  mav::FrameDecoder decoder_;
  mavlink_status_t tx_{};  // our sequence numbers (the autopilot's alone) and signing
  uint32_t gcs_heartbeats_ = 0;
  uint32_t interval_requests_ = 0;
  uint32_t timesync_answers_ = 0;
  std::function<int64_t()> boot_ns_;
};

}  // namespace uavloc::sim
