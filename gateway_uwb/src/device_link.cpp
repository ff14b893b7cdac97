#include "uavloc/uwb/device_link.hpp"

#include <poll.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <optional>
#include <thread>

#include "uavloc/uwb/serial_port.hpp"

namespace uavloc::uwb {

std::chrono::milliseconds Backoff::next() {
  const auto d = next_;
  next_ = std::min(max_, next_ * 2);
  return d;
}

DeviceLink::DeviceLink(LinkOptions opt, const Clock& clock, StreamStats& stats, EpochSink sink)
    : opt_(std::move(opt)), clock_(clock), stats_(stats), sink_(std::move(sink)) {}

std::string DeviceLink::last_error() const {
  std::lock_guard lock(mu_);
  return last_error_;
}

void DeviceLink::set_error(std::string e) {
  std::lock_guard lock(mu_);
  last_error_ = std::move(e);
}

bool DeviceLink::pause(std::chrono::milliseconds d,
                       const std::function<bool()>& stop_requested) const {
  const auto until = std::chrono::steady_clock::now() + d;
  while (!stop_requested()) {
    const auto left = until - std::chrono::steady_clock::now();
    if (left <= std::chrono::steady_clock::duration::zero()) return true;
    std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(left, opt_.poll_period));
  }
  return false;
}

void DeviceLink::run(const std::function<bool()>& stop_requested) {
  Backoff backoff(opt_.backoff_initial, opt_.backoff_max);
  bool ever_opened = false;
  bool failing = false;  // in a series of failed opens (logged once at warn)
  std::vector<char> buf(4096);
  bool gap_open = false;  // the device was lost and does not stream again yet
  int64_t lost_at_ns = 0;

  while (!stop_requested()) {
    state_ = State::kWaiting;
    std::string err;
    auto port = SerialPort::open(opt_.device, opt_.baud, &err);
    if (!port) {
      ++stats_.open_failures;
      if (!failing) {
        spdlog::warn("uwb: cannot open {}; retrying with backoff", err);
        set_error(err);
      } else {
        spdlog::debug("uwb: cannot open {}", err);
      }
      failing = true;
      if (!pause(backoff.next(), stop_requested)) break;
      continue;
    }
    failing = false;
    if (ever_opened) ++stats_.reconnects;
    ever_opened = true;
    backoff.reset();
    state_ = State::kConnected;
    spdlog::info("uwb: opened {} at {} baud, mode {}", opt_.device, opt_.baud, to_string(opt_.mode));

    const int fd = port->fd();
    auto session = make_session(opt_.mode, fd, opt_.session, stats_, sink_);
    session->start(clock_.now_ns());
    std::string lost;  // why the device was lost; empty while it works
    while (lost.empty() && !stop_requested()) {
      pollfd p{fd, POLLIN, 0};
      const int rc = ::poll(&p, 1, static_cast<int>(opt_.poll_period.count()));
      if (rc < 0 && errno != EINTR) lost = std::string("poll: ") + std::strerror(errno);
      if (rc > 0 && (p.revents & POLLIN)) {
        for (;;) {  // drain what is there
          const ssize_t n = ::read(fd, buf.data(), buf.size());
          if (n > 0) {
            session->on_bytes(std::string_view(buf.data(), static_cast<size_t>(n)), clock_.now_ns());
            if (static_cast<size_t>(n) < buf.size()) break;
          } else if (n == 0) {
            lost = "end of file";
            break;
          } else if (errno == EINTR) {
            continue;
          } else if (errno == EAGAIN || errno == EWOULDBLOCK) {
            break;
          } else {
            lost = std::string("read: ") + std::strerror(errno);
            break;
          }
        }
      }
      if (lost.empty() && rc > 0 && (p.revents & (POLLHUP | POLLERR | POLLNVAL))) lost = "hang-up";
      if (!lost.empty()) break;
      session->on_tick(clock_.now_ns());
      state_ = session->streaming() ? State::kStreaming : State::kConnected;
      if (gap_open && session->streaming()) {
        const int64_t gap_ns = clock_.now_ns() - lost_at_ns;
        stats_.gap_ms += static_cast<uint64_t>(std::max<int64_t>(0, gap_ns / 1'000'000));
        spdlog::info("uwb: {} streaming again after a gap of {:.1f} s", opt_.device, gap_ns * 1e-9);
        set_error(fmt::format("{}; streaming again after {:.1f} s", last_error(), gap_ns * 1e-9));
        gap_open = false;
      }
    }
    if (!lost.empty()) {
      ++stats_.disconnects;
      if (!gap_open) lost_at_ns = clock_.now_ns();
      gap_open = true;
      spdlog::warn("uwb: lost {} ({}); reopening", opt_.device, lost);
      set_error(opt_.device + ": " + lost);
      if (!pause(backoff.next(), stop_requested)) break;
      continue;
    }
    session->stop();  // stop requested: leave the module in TLV mode
    break;
  }
  state_ = State::kStopped;
}

}  // namespace uavloc::uwb
