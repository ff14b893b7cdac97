#include "uavloc/uwb/rate_limiter.hpp"

namespace uavloc::uwb {

uint64_t RateLimiter::hit(size_t key, int64_t now_ns) {
  Slot& s = slots_[key];
  ++s.pending;
  if (s.reported && now_ns - s.last_report_ns < period_ns_) return 0;
  s.reported = true;
  s.last_report_ns = now_ns;
  const uint64_t n = s.pending;
  s.pending = 0;
  return n;
}

}  // namespace uavloc::uwb
