#pragma once
// What uavloc-gateway-mavlink does on the link as a ground station, without I/O, DDS or a clock
// of its own (the executable reads the link, passes each read's bytes with the time, and publishes
// what the listener is told):
// - decodes the frames (MAVLink 1/2, signing: decoder.hpp) and tracks the drone (pose_tracker.hpp);
// - sends its HEARTBEAT every heartbeat_period and, once the autopilot is known, a TIMESYNC
//   request (ts1 = our UTC) with it;
// - asks the autopilot for the streams it needs (SET_MESSAGE_INTERVAL: GLOBAL_POSITION_INT and
//   GPS_RAW_INT at 10 Hz, HOME_POSITION and SYSTEM_TIME at 1 Hz) when the link comes up or back,
//   when the autopilot rebooted (its boot time went back), and again while no position came for
//   rerequest_after since the last position or request (a lost request on UDP or a radio, a stream
//   the autopilot stopped);
// - on a link loss, a last pose that says "from here on nothing is known" (unusable, LINK_LOST), so
//   no range is associated across the outage.
// Time is injected: `utc_ns` (the station clock: stamps, TIMESYNC, signing) and `mono_ns` (a
// monotonic clock: the heartbeat schedule) come with every call, so tests drive it with a fake link
// and a fake clock. Not thread-safe: one link, one thread.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>

#include "uavloc/mavlink/decoder.hpp"
#include "uavloc/mavlink/pose_tracker.hpp"
#include "uavloc/mavlink/signing.hpp"

namespace uavloc::mav {

inline constexpr uint8_t kGcsSysid = 255;  // the conventional ground-station system id
inline constexpr uint8_t kGcsCompid = MAV_COMP_ID_MISSIONPLANNER;

// What the ground station tells its owner; every method has a default that ignores it.
class GroundStationListener {
 public:
  virtual ~GroundStationListener() = default;
  virtual void on_pose(const Pose&) {}  // a pose to publish (the link-lost one included)
  virtual void on_link_up(uint8_t /*sysid*/, bool /*regained*/) {}
  virtual void on_link_lost() {}
  // The autopilot's first HOME_POSITION: its horizontal distance from the config's HOME.
  virtual void on_autopilot_home(const geo::Geodetic& /*home*/, double /*from_config_m*/) {}
  virtual void on_time_source(TimeSource, int64_t /*offset_ns*/) {}
  virtual void on_reboot() {}
  virtual void on_unsigned_accepted() {}  // the first unsigned frame accepted
  virtual void on_rejected(SigningReject, const mavlink_message_t&) {}
};

class GroundStation {
 public:
  struct Params {
    PoseTracker::Params tracker;
    bool datagrams = false;                       // UDP: each read is one datagram
    int64_t heartbeat_period_ns = 1'000'000'000;  // HEARTBEAT (and TIMESYNC) period
    int64_t rerequest_after_ns = 2'000'000'000;   // no position for this long: ask again
  };
  using Send = std::function<void(const uint8_t* data, size_t n)>;

  // `send` writes to the link; `signing` (may be null) verifies what arrives and signs what is sent.
  GroundStation(const geo::EnuFrame& home, Params p, std::shared_ptr<Signing> signing, Send send,
                GroundStationListener& listener);

  // One read's bytes (n may be 0: the read timed out) that arrived at utc_ns / mono_ns.
  void on_read(const uint8_t* data, size_t n, int64_t utc_ns, int64_t mono_ns);

  const PoseTracker& tracker() const { return tracker_; }
  const DecoderStats& decoder_stats() const { return decoder_.stats(); }
  uint64_t requests_sent() const { return requests_sent_; }  // SET_MESSAGE_INTERVAL rounds

 private:
  void on_frame(const mavlink_message_t& m, int64_t utc_ns);
  void send(mavlink_message_t& m);
  void send_heartbeat();
  void send_timesync(int64_t utc_ns);
  void request_streams(int64_t utc_ns);

  geo::EnuFrame home_;
  Params params_;
  std::shared_ptr<Signing> signing_;
  Send send_;
  GroundStationListener& listener_;
  FrameDecoder decoder_;
  PoseTracker tracker_;
  mavlink_status_t tx_{};  // our sequence numbers and, with a key, signing of what we send
  std::optional<int64_t> next_heartbeat_mono_ns_;
  int64_t last_position_ns_ = 0;
  int64_t last_request_ns_ = 0;
  std::optional<Pose> last_;
  TimeSource source_ = TimeSource::kNone;
  uint32_t reboots_ = 0;
  bool home_checked_ = false;
  bool unsigned_reported_ = false;
  uint64_t requests_sent_ = 0;
};

}  // namespace uavloc::mav
