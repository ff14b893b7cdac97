#pragma once
// Maps the autopilot's time since boot (time_boot_ms, TIMESYNC tc1) onto station UTC, so a pose is
// stamped with the autopilot's measurement time, not its arrival time.
//
// Model: station = boot + offset. Three sources of the offset, best first:
//  1. TIMESYNC round trips (the station's own clock at both ends): offset = (sent + received)/2 -
//     tc1, uncertain by at most rtt/2. The sample with the smallest RTT among the last
//     kTimesyncWindow is used (the least-queued exchange is the most symmetric).
//  2. SYSTEM_TIME (the autopilot's GPS-disciplined UTC): offset = time_unix_usec - time_boot_ms,
//     median of the last kSystemTimeWindow. Used only while it agrees with the arrival bound below
//     (not later than arrival + utc_tolerance, not earlier than arrival - max_latency): an autopilot
//     without GPS time, or a station clock that is not UTC, must not shift every stamp.
//  3. Arrival bound: arrival = boot + offset + delay with delay >= 0, so the smallest
//     (arrival - boot) over the last arrival_window is the best upper bound of the offset; the
//     mapped stamp never lies after the arrival.
// Reboot: a boot time that jumps back by more than reboot_jump means the autopilot restarted; every
// estimate starts over (counted in reboots()).
// Not thread-safe: one link, one thread.
#include <cstdint>
#include <deque>
#include <optional>

namespace uavloc::mav {

enum class TimeSource { kNone, kArrival, kSystemTime, kTimesync };
const char* to_string(TimeSource s);

struct TimeMapStats {
  uint64_t timesync_samples = 0;
  uint64_t timesync_rejected = 0;   // RTT negative or too long
  uint64_t system_time_samples = 0;
  uint64_t system_time_rejected = 0;  // disagreed with the arrival bound (or no GPS time)
  uint32_t reboots = 0;
};

class BootTimeMapper {
 public:
  static constexpr int64_t kRebootJumpNs = 1'000'000'000;
  static constexpr size_t kTimesyncWindow = 8;
  static constexpr size_t kSystemTimeWindow = 5;

  struct Params {
    int64_t reboot_jump_ns = kRebootJumpNs;
    int64_t arrival_window_ns = 60'000'000'000;  // the bound follows clock drift over this span
    int64_t max_rtt_ns = 500'000'000;
    int64_t utc_tolerance_ns = 50'000'000;
    int64_t max_latency_ns = 2'000'000'000;
  };

  BootTimeMapper() : BootTimeMapper(Params{}) {}
  explicit BootTimeMapper(Params p) : p_(p) {}

  // A message stamped boot_ns (autopilot boot time) arrived at arrival_ns (station time): feeds
  // the arrival bound and returns the message's station-time stamp.
  int64_t map(int64_t boot_ns, int64_t arrival_ns);
  // Station-time stamp of boot_ns with the current estimate, without observing anything.
  std::optional<int64_t> to_station(int64_t boot_ns) const;

  void on_system_time(uint64_t time_unix_us, uint32_t time_boot_ms, int64_t arrival_ns);
  // A TIMESYNC answer: our request left at sent_ns (its ts1), the autopilot answered with its boot
  // time tc1_ns, and the answer arrived at received_ns.
  void on_timesync(int64_t sent_ns, int64_t tc1_ns, int64_t received_ns);

  bool synced() const { return source() != TimeSource::kNone; }
  TimeSource source() const;
  int64_t offset_ns() const;  // 0 when not synced
  uint32_t reboots() const { return stats_.reboots; }
  const TimeMapStats& stats() const { return stats_; }

 private:
  struct Bound {
    int64_t arrival_ns;
    int64_t offset_ns;
  };
  struct Exchange {
    int64_t rtt_ns;
    int64_t offset_ns;
  };
  // Reboot detection on any autopilot boot time (resets every estimate on a jump back).
  void observe_boot(int64_t boot_ns);
  void reset();
  std::optional<int64_t> arrival_bound() const;
  std::optional<int64_t> system_time_offset() const;

  Params p_;
  bool have_boot_ = false;
  int64_t last_boot_ns_ = 0;
  std::deque<Bound> bounds_;  // monotonic: offsets increasing from front to back
  std::deque<Exchange> exchanges_;
  std::deque<int64_t> system_offsets_;
  TimeMapStats stats_;
};

}  // namespace uavloc::mav
