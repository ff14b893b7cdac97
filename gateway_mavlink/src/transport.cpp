#include "uavloc/mavlink/transport.hpp"

#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>
#include <thread>

#include "uavloc/mavlink/udp.hpp"

namespace uavloc::mav {
namespace {

using Clock = std::chrono::steady_clock;

unsigned speed_for(const Endpoint& e);

class UdpTransport final : public ByteLink {
 public:
  explicit UdpTransport(const Endpoint& e) : learn_peer_(e.transport == Transport::kUdpIn) {
    if (learn_peer_) {
      socket_.bind(e.host, e.port);
    } else {
      socket_.bind("0.0.0.0", 0);
      socket_.set_peer(e.host, e.port);
    }
    ++stats_.connects;
  }
  size_t read(uint8_t* buf, size_t cap, std::chrono::milliseconds timeout) override {
    return socket_.recv(buf, cap, timeout, learn_peer_);
  }
  bool write(const uint8_t* data, size_t n) override {
    if (socket_.send(data, n)) return true;
    if (socket_.has_peer()) ++stats_.write_failures;
    return false;
  }
  bool connected() const override { return socket_.has_peer(); }

 private:
  bool learn_peer_;
  net::UdpSocket socket_;
};

// A file descriptor that (re)opens with backoff: shared by TCP and serial.
class ReconnectingFd : public ByteLink {
 public:
  ReconnectingFd(std::string what, const TransportOptions& o) : what_(std::move(what)), backoff_(o.backoff_initial, o.backoff_max) {}
  ~ReconnectingFd() override { close_fd(); }

  size_t read(uint8_t* buf, size_t cap, std::chrono::milliseconds timeout) override {
    const auto deadline = Clock::now() + timeout;
    if (fd_ < 0) {
      try_open();
      if (fd_ < 0) {
        // Not connected: wait out the timeout so the caller's loop keeps its pace.
        std::this_thread::sleep_until(deadline);
        return 0;
      }
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(std::max<int64_t>(0, left.count())));
    if (r <= 0) return 0;
    if (p.revents & POLLIN) {
      const ssize_t n = ::read(fd_, buf, cap);
      if (n > 0) return static_cast<size_t>(n);
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
      lost(n == 0 ? "closed by the other end" : std::strerror(errno));
      return 0;
    }
    if (p.revents & (POLLHUP | POLLERR | POLLNVAL)) lost("hang-up");
    return 0;
  }

  bool write(const uint8_t* data, size_t n) override {
    if (fd_ < 0) return false;
    size_t done = 0;
    while (done < n) {
      const ssize_t w = ::write(fd_, data + done, n - done);
      if (w > 0) {
        done += static_cast<size_t>(w);
      } else if (w < 0 && errno == EINTR) {
        continue;
      } else {
        // EAGAIN: the link cannot take more now (slow radio): drop the rest of this frame rather
        // than block the reader; a real error: the connection is gone.
        ++stats_.write_failures;
        if (w < 0 && errno != EAGAIN) lost(std::strerror(errno));
        return false;
      }
    }
    return true;
  }

  bool connected() const override { return fd_ >= 0; }

 protected:
  // Returns an open non-blocking fd, or -1 with errno set.
  virtual int open_fd() = 0;

 private:
  void try_open() {
    const auto now = Clock::now();
    if (!backoff_.due(now)) return;
    fd_ = open_fd();
    if (fd_ >= 0) {
      ++stats_.connects;
      backoff_.reset();
      spdlog::info("MAVLink {} connected", what_);
      return;
    }
    ++stats_.connect_failures;
    if (stats_.connect_failures == 1 || backoff_.next_delay() < std::chrono::seconds(5)) {
      spdlog::warn("MAVLink {}: {}; retrying in {} ms", what_, std::strerror(errno), backoff_.next_delay().count());
    }
    backoff_.failed(now);
  }
  void lost(const std::string& why) {
    spdlog::warn("MAVLink {} lost: {}; reconnecting", what_, why);
    ++stats_.disconnects;
    close_fd();
    backoff_.failed(Clock::now());
  }
  void close_fd() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

  std::string what_;
  Backoff backoff_;
  int fd_ = -1;
};

class TcpTransport final : public ReconnectingFd {
 public:
  TcpTransport(const Endpoint& e, const TransportOptions& o)
      : ReconnectingFd(e.str(), o), addr_(net::resolve_ipv4(e.host, e.port)) {}

 protected:
  int open_fd() override {
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (fd < 0) return -1;
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr_), sizeof addr_) != 0 && errno != EINPROGRESS) {
      const int err = errno;
      ::close(fd);
      errno = err;
      return -1;
    }
    // Wait for the handshake (bounded: a black-holed host must not stall the I/O loop for long).
    pollfd p{fd, POLLOUT, 0};
    int err = ETIMEDOUT;
    if (::poll(&p, 1, 1000) == 1) {
      socklen_t len = sizeof err;
      if (::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) != 0) err = errno;
    }
    if (err != 0) {
      ::close(fd);
      errno = err;
      return -1;
    }
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    return fd;
  }

 private:
  sockaddr_in addr_;
};

unsigned speed_for(const Endpoint& e) {
  try {
    return baud_constant(e.baud);
  } catch (const std::invalid_argument& err) {
    throw std::invalid_argument(e.str() + ": " + err.what());
  }
}

class SerialTransport final : public ReconnectingFd {
 public:
  SerialTransport(const Endpoint& e, const TransportOptions& o)
      : ReconnectingFd(e.str(), o), device_(e.device), speed_(speed_for(e)) {}

 protected:
  int open_fd() override {
    const int fd = ::open(device_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) return -1;
    termios t{};
    if (::tcgetattr(fd, &t) != 0) {
      const int err = errno;
      ::close(fd);
      errno = err;
      return -1;
    }
    ::cfmakeraw(&t);
    t.c_cflag |= CLOCAL | CREAD;
    t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | CRTSCTS);
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    ::cfsetispeed(&t, static_cast<speed_t>(speed_));
    ::cfsetospeed(&t, static_cast<speed_t>(speed_));
    if (::tcsetattr(fd, TCSANOW, &t) != 0) {
      const int err = errno;
      ::close(fd);
      errno = err;
      return -1;
    }
    ::tcflush(fd, TCIOFLUSH);
    return fd;
  }

 private:
  std::string device_;
  unsigned speed_;
};

}  // namespace

unsigned baud_constant(uint32_t baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 1500000: return B1500000;
    case 2000000: return B2000000;
    case 3000000: return B3000000;
    case 4000000: return B4000000;
    default:
      throw std::invalid_argument("unsupported serial baud rate " + std::to_string(baud) +
                                  " (use 9600, 19200, 38400, 57600, 115200, 230400, 460800, 500000, 921600, "
                                  "1000000, 1500000, 2000000, 3000000 or 4000000)");
  }
}

std::unique_ptr<ByteLink> open_transport(const Endpoint& e, const TransportOptions& o) {
  switch (e.transport) {
    case Transport::kUdpIn:
    case Transport::kUdpOut: return std::make_unique<UdpTransport>(e);
    case Transport::kTcp: return std::make_unique<TcpTransport>(e, o);
    case Transport::kSerial: return std::make_unique<SerialTransport>(e, o);
  }
  throw std::invalid_argument("unknown transport");
}

}  // namespace uavloc::mav
