#pragma once
// Injectable clocks (STYLE 10): anything with timeouts, staleness or rates takes a Clock so that
// tests drive time with FakeClock instead of sleeping.
#include <atomic>
#include <chrono>
#include <cstdint>

namespace uavloc {

// Station time: UTC nanoseconds.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual int64_t now_ns() const = 0;
};

class SystemClock final : public Clock {
 public:
  int64_t now_ns() const override {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
  }
  static const SystemClock& instance() {
    static const SystemClock c;
    return c;
  }
};

// Thread-safe manually driven clock for tests.
class FakeClock final : public Clock {
 public:
  explicit FakeClock(int64_t start_ns = 1'700'000'000'000'000'000) : t_(start_ns) {}
  int64_t now_ns() const override { return t_.load(); }
  void set(int64_t t) { t_.store(t); }
  void advance(std::chrono::nanoseconds d) { t_.fetch_add(d.count()); }

 private:
  std::atomic<int64_t> t_;
};

inline constexpr int64_t kNsPerSec = 1'000'000'000;
inline double ns_to_s(int64_t ns) { return static_cast<double>(ns) * 1e-9; }
inline int64_t s_to_ns(double s) { return static_cast<int64_t>(s * 1e9); }

}  // namespace uavloc
