#pragma once
// Maps the autopilot's time_boot_ms onto station UTC so a pose is stamped with the autopilot's
// measurement time, not its arrival time.
//
// Model: arrival = boot + offset + delay, delay >= 0. The smallest (arrival - boot) seen since
// the last reset is the best upper bound of the offset (the least-delayed sample), so the mapped
// stamp never lies after the arrival and converges to the true measurement time as soon as one
// sample arrives with little delay. Boot time jumping back by more than kRebootJump means the
// autopilot rebooted: the estimate starts over (counted in reboots()).
#include <cstdint>
#include <limits>

namespace uavloc::mav {

class BootTimeMapper {
 public:
  static constexpr int64_t kRebootJumpNs = 1'000'000'000;

  // Returns the station-time stamp of a message stamped boot_ns (autopilot boot time) that arrived
  // at arrival_ns (station time).
  int64_t map(int64_t boot_ns, int64_t arrival_ns) {
    if (have_ && boot_ns + kRebootJumpNs < last_boot_ns_) {
      have_ = false;
      ++reboots_;
    }
    const int64_t candidate = arrival_ns - boot_ns;
    if (!have_ || candidate < offset_ns_) offset_ns_ = candidate;
    have_ = true;
    last_boot_ns_ = boot_ns;
    return boot_ns + offset_ns_;
  }
  bool synced() const { return have_; }
  int64_t offset_ns() const { return offset_ns_; }
  uint32_t reboots() const { return reboots_; }

 private:
  bool have_ = false;
  int64_t offset_ns_ = 0;
  int64_t last_boot_ns_ = 0;
  uint32_t reboots_ = 0;
};

}  // namespace uavloc::mav
