#pragma once
// The simulated autopilot's side of the MAVLink link: builds the frames an ArduPilot copter sends
// (HEARTBEAT, GLOBAL_POSITION_INT, GPS_RAW_INT, HOME_POSITION) with the mavgen-generated library,
// and reads what the ground station sends (its HEARTBEAT, SET_MESSAGE_INTERVAL requests, which it
// acknowledges with COMMAND_ACK as ArduPilot does). Not thread-safe.
#include <cstdint>
#include <functional>
#include <vector>

#include "uavloc/mavlink/decoder.hpp"
#include "uavloc/mavlink/geodesy.hpp"

namespace uavloc::sim {

class SimAutopilot {
 public:
  using Frame = std::vector<uint8_t>;
  explicit SimAutopilot(uint8_t sysid = 1, uint8_t compid = MAV_COMP_ID_AUTOPILOT1);

  Frame heartbeat(bool armed) ;
  Frame global_position(uint32_t boot_ms, const geo::Geodetic& g, double alt_rel_m,
                        const Eigen::Vector3d& vel_enu_mps);
  Frame gps_raw(uint64_t boot_us, const geo::Geodetic& g, uint8_t fix_type, double h_acc_m, double v_acc_m);
  Frame home_position(const geo::Geodetic& home);

  // Feeds bytes from the ground station; replies (COMMAND_ACK) are returned for sending.
  std::vector<Frame> receive(const uint8_t* data, size_t n);
  bool gcs_seen() const { return gcs_heartbeats_ > 0; }
  uint32_t interval_requests() const { return interval_requests_; }

 private:
  Frame finish(mavlink_message_t& m);
  uint8_t sysid_, compid_;
  mav::FrameDecoder decoder_;
  uint32_t gcs_heartbeats_ = 0;
  uint32_t interval_requests_ = 0;
};

}  // namespace uavloc::sim
