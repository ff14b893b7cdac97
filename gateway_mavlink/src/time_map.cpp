#include "uavloc/mavlink/time_map.hpp"

#include <algorithm>
#include <vector>

namespace uavloc::mav {

const char* to_string(TimeSource s) {
  switch (s) {
    case TimeSource::kNone: return "none";
    case TimeSource::kArrival: return "arrival";
    case TimeSource::kSystemTime: return "system_time";
    case TimeSource::kTimesync: return "timesync";
  }
  return "?";
}

void BootTimeMapper::reset() {
  bounds_.clear();
  exchanges_.clear();
  system_offsets_.clear();
}

void BootTimeMapper::observe_boot(int64_t boot_ns) {
  if (have_boot_ && boot_ns + p_.reboot_jump_ns < last_boot_ns_) {
    reset();
    ++stats_.reboots;
    last_boot_ns_ = boot_ns;
  }
  // The largest boot time seen: slightly reordered datagrams must not look like a reboot.
  if (!have_boot_ || boot_ns > last_boot_ns_) last_boot_ns_ = boot_ns;
  have_boot_ = true;
}

int64_t BootTimeMapper::map(int64_t boot_ns, int64_t arrival_ns) {
  observe_boot(boot_ns);
  const int64_t candidate = arrival_ns - boot_ns;
  // Sliding-window minimum: drop larger offsets behind the new one, expired ones in front.
  while (!bounds_.empty() && bounds_.back().offset_ns >= candidate) bounds_.pop_back();
  bounds_.push_back({arrival_ns, candidate});
  while (bounds_.front().arrival_ns < arrival_ns - p_.arrival_window_ns) bounds_.pop_front();
  return boot_ns + offset_ns();
}

std::optional<int64_t> BootTimeMapper::to_station(int64_t boot_ns) const {
  if (!synced()) return std::nullopt;
  return boot_ns + offset_ns();
}

void BootTimeMapper::on_system_time(uint64_t time_unix_us, uint32_t time_boot_ms, int64_t arrival_ns) {
  const int64_t boot_ns = static_cast<int64_t>(time_boot_ms) * 1'000'000;
  map(boot_ns, arrival_ns);  // SYSTEM_TIME is itself a stamped message: feeds the bound
  // Before GPS time ArduPilot sends 0; anything before 2001 is no UTC either.
  if (time_unix_us < 1'000'000'000'000'000ull) {
    ++stats_.system_time_rejected;
    return;
  }
  ++stats_.system_time_samples;
  system_offsets_.push_back(static_cast<int64_t>(time_unix_us) * 1000 - boot_ns);
  while (system_offsets_.size() > kSystemTimeWindow) system_offsets_.pop_front();
  if (!system_time_offset()) ++stats_.system_time_rejected;
}

void BootTimeMapper::on_timesync(int64_t sent_ns, int64_t tc1_ns, int64_t received_ns) {
  observe_boot(tc1_ns);
  const int64_t rtt = received_ns - sent_ns;
  if (rtt < 0 || rtt > p_.max_rtt_ns) {
    ++stats_.timesync_rejected;
    return;
  }
  ++stats_.timesync_samples;
  exchanges_.push_back({rtt, sent_ns + rtt / 2 - tc1_ns});
  while (exchanges_.size() > kTimesyncWindow) exchanges_.pop_front();
}

std::optional<int64_t> BootTimeMapper::arrival_bound() const {
  if (bounds_.empty()) return std::nullopt;
  return bounds_.front().offset_ns;
}

std::optional<int64_t> BootTimeMapper::system_time_offset() const {
  if (system_offsets_.empty()) return std::nullopt;
  std::vector<int64_t> v(system_offsets_.begin(), system_offsets_.end());
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  const int64_t median = v[v.size() / 2];
  const auto bound = arrival_bound();
  if (!bound) return std::nullopt;
  // Mapped stamps later than arrival (autopilot UTC ahead) or implausibly early: not our UTC.
  if (median > *bound + p_.utc_tolerance_ns || median < *bound - p_.max_latency_ns) return std::nullopt;
  return median;
}

TimeSource BootTimeMapper::source() const {
  if (!exchanges_.empty()) return TimeSource::kTimesync;
  if (system_time_offset()) return TimeSource::kSystemTime;
  if (!bounds_.empty()) return TimeSource::kArrival;
  return TimeSource::kNone;
}

int64_t BootTimeMapper::offset_ns() const {
  switch (source()) {
    case TimeSource::kTimesync: {
      const auto best = std::min_element(exchanges_.begin(), exchanges_.end(),
                                         [](const Exchange& a, const Exchange& b) { return a.rtt_ns < b.rtt_ns; });
      return best->offset_ns;
    }
    case TimeSource::kSystemTime: return *system_time_offset();
    case TimeSource::kArrival: return *arrival_bound();
    case TimeSource::kNone: return 0;
  }
  return 0;
}

}  // namespace uavloc::mav
