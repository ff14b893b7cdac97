#pragma once
// A serial device opened the way every DWM1001 driver does: raw, 8N1, no flow control, at a
// given baud (the same calls work on a pseudo-terminal slave, which is how the simulator is read).
// The descriptor is non-blocking: read() returns -1/EAGAIN when there is nothing to read, never 0
// (0 means EOF).
#include <chrono>
#include <optional>
#include <string>
#include <string_view>

namespace uavloc::uwb {

// Whether `baud` is a rate termios can set (1200 ... 4000000, the standard steps).
bool is_supported_baud(int baud);

class SerialPort {
 public:
  // Opens `path` (O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC), sets raw 8N1 at `baud` and discards
  // stale input. On failure returns nullopt and, if `error` is set, a message naming the path and
  // the reason (e.g. "/dev/ttyACM0: No such file or directory").
  static std::optional<SerialPort> open(const std::string& path, int baud, std::string* error);

  SerialPort(SerialPort&& o) noexcept;
  SerialPort& operator=(SerialPort&& o) noexcept;
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;
  ~SerialPort();

  int fd() const { return fd_; }

 private:
  explicit SerialPort(int fd) : fd_(fd) {}
  int fd_ = -1;
};

// Writes all of `data` to a (possibly non-blocking) descriptor, waiting for it to become writable
// for at most `timeout` in total. Returns false on error or timeout.
bool write_all(int fd, std::string_view data,
               std::chrono::milliseconds timeout = std::chrono::milliseconds(500));

}  // namespace uavloc::uwb
