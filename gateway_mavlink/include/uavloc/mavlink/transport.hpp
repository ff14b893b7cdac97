#pragma once
// Byte transports for a MAVLink link, one per URL scheme (url.hpp):
//   udpin   bound socket; replies go to the last sender (nothing is sent before one was heard)
//   udpout  sends to a fixed peer, receives on the same socket
//   tcp     client; a refused or dropped connection is retried with exponential backoff
//   serial  raw 8N1 tty at the URL's baud; a device that disappears (USB replug: read error,
//           hang-up) is closed and reopened with backoff until it is back
// read() waits at most `timeout` and never throws for a lost connection: it reports
// connected() == false and retries on later calls, so a gateway keeps running through outages.
// Configuration errors (bad bind address, unsupported baud) throw std::system_error /
// std::invalid_argument at open_transport(). Not thread-safe: one I/O thread per link.
#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "uavloc/mavlink/url.hpp"

namespace uavloc::mav {

// Exponential backoff: first retry after `initial`, doubling up to `max`; reset() after success.
class Backoff {
 public:
  using Clock = std::chrono::steady_clock;
  Backoff(std::chrono::milliseconds initial, std::chrono::milliseconds max) : initial_(initial), max_(max), next_delay_(initial) {}
  bool due(Clock::time_point now) const { return now >= next_try_; }
  // A try failed at `now`: the next one is due after the current delay, which then doubles.
  void failed(Clock::time_point now) {
    next_try_ = now + next_delay_;
    next_delay_ = std::min(next_delay_ * 2, max_);
  }
  void reset() {
    next_delay_ = initial_;
    next_try_ = {};
  }
  std::chrono::milliseconds next_delay() const { return next_delay_; }

 private:
  std::chrono::milliseconds initial_, max_, next_delay_;
  Clock::time_point next_try_{};
};

struct TransportStats {
  uint64_t connects = 0;     // successful (re)connections / device opens
  uint64_t disconnects = 0;  // connection or device lost
  uint64_t connect_failures = 0;
  uint64_t write_failures = 0;
};

class ByteLink {
 public:
  virtual ~ByteLink() = default;
  // Waits up to timeout for bytes; returns how many were read (0: none, or not connected).
  virtual size_t read(uint8_t* buf, size_t cap, std::chrono::milliseconds timeout) = 0;
  // Sends all of data; false when not connected / no peer yet / the write failed.
  virtual bool write(const uint8_t* data, size_t n) = 0;
  virtual bool connected() const = 0;
  const TransportStats& stats() const { return stats_; }

 protected:
  TransportStats stats_;
};

struct TransportOptions {
  std::chrono::milliseconds backoff_initial{250};
  std::chrono::milliseconds backoff_max{5000};
};

std::unique_ptr<ByteLink> open_transport(const Endpoint& e, const TransportOptions& o = {});

// termios speed constant for a baud rate; throws std::invalid_argument naming unsupported rates.
unsigned baud_constant(uint32_t baud);

}  // namespace uavloc::mav
