#pragma once
// The device side of the gateway: open the serial device, run a Session on it, and when the device
// is missing or vanishes (open failure, read error, EOF, hang-up) retry with exponential backoff.
// This is also how the gateway waits for the simulator's pseudo-terminal to appear.
//
// DeviceLink::run() blocks on the calling thread (the device thread) until stop_requested() turns
// true; it polls with a short timeout (poll_period) so that shutdown is prompt, then stops the
// session (the shell is left in TLV mode) and closes the device. The sink is called on that
// thread. state(), last_error() and the StreamStats may be read from any thread.
#include <atomic>
#include <chrono>
#include <functional>
#include <mutex>
#include <string>

#include "uavloc/runtime/clock.hpp"
#include "uavloc/uwb/session.hpp"

namespace uavloc::uwb {

// Reconnect delays: initial, doubling up to max; reset() after a successful open.
class Backoff {
 public:
  explicit Backoff(std::chrono::milliseconds initial = std::chrono::milliseconds(100),
                   std::chrono::milliseconds max = std::chrono::milliseconds(2000))
      : initial_(initial), max_(max), next_(initial) {}
  // The delay to wait now; the following one doubles (capped at max).
  std::chrono::milliseconds next();
  void reset() { next_ = initial_; }

 private:
  std::chrono::milliseconds initial_;
  std::chrono::milliseconds max_;
  std::chrono::milliseconds next_;
};

struct LinkOptions {
  std::string device;
  int baud = 115200;
  Mode mode = Mode::kShell;
  SessionOptions session;
  std::chrono::milliseconds poll_period{50};
  std::chrono::milliseconds backoff_initial{100};
  std::chrono::milliseconds backoff_max{2000};
};

class DeviceLink {
 public:
  enum class State : uint8_t { kWaiting, kConnected, kStreaming, kStopped };

  // clock: arrival stamps and session timeouts (SystemClock in the gateway).
  DeviceLink(LinkOptions opt, const Clock& clock, StreamStats& stats, EpochSink sink);

  void run(const std::function<bool()>& stop_requested);

  State state() const { return state_.load(); }
  std::string last_error() const;

 private:
  void set_error(std::string e);
  // Sleeps `d` in poll_period slices; returns false as soon as a stop is requested.
  bool pause(std::chrono::milliseconds d, const std::function<bool()>& stop_requested) const;

  LinkOptions opt_;
  const Clock& clock_;
  StreamStats& stats_;
  EpochSink sink_;
  std::atomic<State> state_{State::kWaiting};
  mutable std::mutex mu_;
  std::string last_error_;
};

}  // namespace uavloc::uwb
