#pragma once
// Helpers for the pty tests: unique link paths, reading with a deadline while pumping the tag.
#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <functional>
#include <stdexcept>
#include <string>

#include "uwb_tag.hpp"

namespace uavloc::uwb::testing {

// A path for the tag's link, unique per test process (ctest runs tests in parallel).
inline std::string temp_link(const std::string& name) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir && *dir ? dir : "/tmp") + "/uavloc-uwb-test-" + std::to_string(getpid()) +
         "-" + name;
}

// Polls `fd` and appends what it reads, calling tag->poll_input() (if given) between reads, until
// done(accumulated) holds or the timeout passes. Returns everything read.
inline std::string read_until(int fd, sim::ShellTag* tag,
                              const std::function<bool(const std::string&)>& done,
                              std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
  std::string got;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done(got) && std::chrono::steady_clock::now() < deadline) {
    if (tag) tag->poll_input();
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 10) > 0 && (p.revents & POLLIN)) {
      char buf[1024];
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n > 0) got.append(buf, static_cast<size_t>(n));
    }
  }
  return got;
}

inline bool contains(const std::string& s, const std::string& what) {
  return s.find(what) != std::string::npos;
}

// Calls step() until pred() holds or the timeout passes; returns pred().
inline bool pump_until(const std::function<bool()>& pred, const std::function<void()>& step,
                       std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    step();
  }
  return true;
}

// A raw pseudo-terminal pair for tests that need a plain byte pipe with tty semantics.
class PtyPair {
 public:
  PtyPair() {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0) {
      throw std::runtime_error("posix_openpt failed");
    }
    char name[256];
    if (::ptsname_r(master_, name, sizeof name) != 0) throw std::runtime_error("ptsname_r failed");
    slave_path_ = name;
    ::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
  }
  ~PtyPair() { ::close(master_); }
  PtyPair(const PtyPair&) = delete;
  PtyPair& operator=(const PtyPair&) = delete;
  int master() const { return master_; }
  const std::string& slave_path() const { return slave_path_; }

 private:
  int master_ = -1;
  std::string slave_path_;
};

}  // namespace uavloc::uwb::testing
