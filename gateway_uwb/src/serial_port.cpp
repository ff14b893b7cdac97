#include "uavloc/uwb/serial_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace uavloc::uwb {

namespace {

std::optional<speed_t> to_speed(int baud) {
  switch (baud) {
    case 1200: return B1200;
    case 2400: return B2400;
    case 4800: return B4800;
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 576000: return B576000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 1500000: return B1500000;
    case 2000000: return B2000000;
    case 3000000: return B3000000;
    case 4000000: return B4000000;
    default: return std::nullopt;
  }
}

bool fail(std::string* error, const std::string& path, const char* what, int err) {
  if (error) *error = path + ": " + what + (what[0] ? ": " : "") + std::strerror(err);
  return false;
}

}  // namespace

bool is_supported_baud(int baud) { return to_speed(baud).has_value(); }

std::optional<SerialPort> SerialPort::open(const std::string& path, int baud, std::string* error) {
  const auto speed = to_speed(baud);
  if (!speed) {
    if (error) *error = path + ": unsupported baud rate " + std::to_string(baud);
    return std::nullopt;
  }
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    fail(error, path, "", errno);
    return std::nullopt;
  }
  SerialPort port(fd);  // closes on every failure path below
  termios tio{};
  if (tcgetattr(fd, &tio) != 0) {
    fail(error, path, "not a serial device (tcgetattr)", errno);
    return std::nullopt;
  }
  cfmakeraw(&tio);  // no echo, no line editing, no CR/NL translation, 8 bits
  tio.c_cflag &= ~static_cast<tcflag_t>(PARENB | CSTOPB | CSIZE | CRTSCTS);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (cfsetispeed(&tio, *speed) != 0 || cfsetospeed(&tio, *speed) != 0 ||
      tcsetattr(fd, TCSANOW, &tio) != 0) {
    fail(error, path, "cannot configure (tcsetattr)", errno);
    return std::nullopt;
  }
  (void)tcflush(fd, TCIFLUSH);  // whatever the device said before we listened is stale
  return port;
}

SerialPort::SerialPort(SerialPort&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}

SerialPort& SerialPort::operator=(SerialPort&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(o.fd_, -1);
  }
  return *this;
}

SerialPort::~SerialPort() {
  if (fd_ >= 0) ::close(fd_);
}

bool write_all(int fd, std::string_view data, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!data.empty()) {
    const ssize_t n = ::write(fd, data.data(), data.size());
    if (n > 0) {
      data.remove_prefix(static_cast<size_t>(n));
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) return false;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return false;
    pollfd p{fd, POLLOUT, 0};
    if (::poll(&p, 1, static_cast<int>(left.count())) < 0 && errno != EINTR) return false;
  }
  return true;
}

}  // namespace uavloc::uwb
