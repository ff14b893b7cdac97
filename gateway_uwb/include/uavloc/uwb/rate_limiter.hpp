#pragma once
// Bounds how often a repeated event is reported (e.g. one log line per parse-error kind per
// second) while still accounting for every occurrence. Time comes from the caller, so tests drive
// it with a FakeClock. Not thread-safe.
#include <cstddef>
#include <cstdint>
#include <map>

namespace uavloc::uwb {

class RateLimiter {
 public:
  explicit RateLimiter(int64_t period_ns) : period_ns_(period_ns) {}

  // Records one occurrence of `key` at now_ns. Returns 0 when it must not be reported, otherwise
  // the number of occurrences since the previous report, this one included.
  uint64_t hit(size_t key, int64_t now_ns);

 private:
  struct Slot {
    bool reported = false;
    int64_t last_report_ns = 0;
    uint64_t pending = 0;
  };
  int64_t period_ns_;
  std::map<size_t, Slot> slots_;
};

}  // namespace uavloc::uwb
