// Transports against real local endpoints: a TCP listener on 127.0.0.1 (port from the mavlink
// test range 14700-14799) and pseudo-terminals standing in for a USB serial device.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <pty.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "uavloc/mavlink/transport.hpp"

namespace uavloc::mav {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

TEST(Backoff, DoublesUpToTheMaximumAndResets) {
  Backoff b(100ms, 350ms);
  const Clock::time_point t0{};
  EXPECT_TRUE(b.due(t0));
  b.failed(t0);
  EXPECT_FALSE(b.due(t0 + 99ms));
  EXPECT_TRUE(b.due(t0 + 100ms));
  b.failed(t0 + 100ms);  // next after 200 ms
  EXPECT_FALSE(b.due(t0 + 299ms));
  EXPECT_TRUE(b.due(t0 + 300ms));
  b.failed(t0 + 300ms);  // 350 ms (capped)
  EXPECT_EQ(b.next_delay(), 350ms);
  b.reset();
  EXPECT_TRUE(b.due(t0));
  EXPECT_EQ(b.next_delay(), 100ms);
}

TEST(Transport, UnsupportedBaudIsNamed) {
  try {
    (void)baud_constant(12345);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("12345"), std::string::npos);
  }
  EXPECT_EQ(baud_constant(57600), static_cast<unsigned>(B57600));
}

// Reads from t until `want` bytes arrived or the deadline passed.
std::string read_some(ByteLink& t, size_t want, std::chrono::seconds limit = 10s) {
  std::string got;
  const auto deadline = Clock::now() + limit;
  uint8_t buf[256];
  while (got.size() < want && Clock::now() < deadline) {
    const size_t n = t.read(buf, sizeof buf, 50ms);
    got.append(reinterpret_cast<const char*>(buf), n);
  }
  return got;
}

class Listener {
 public:
  explicit Listener(uint16_t port) : fd_(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0)) {
    const int one = 1;
    ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd_, 4) != 0) {
      throw std::runtime_error("listen on 127.0.0.1:" + std::to_string(port));
    }
  }
  ~Listener() { ::close(fd_); }
  // Accepts one connection within the deadline, or returns -1. The client side connects from
  // the reader's read() calls, so the caller pumps `client` while waiting.
  int accept_while(ByteLink& client) {
    const auto deadline = Clock::now() + 10s;
    while (Clock::now() < deadline) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 0) == 1) return ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
      uint8_t b[16];
      (void)client.read(b, sizeof b, 20ms);
    }
    return -1;
  }

 private:
  int fd_;
};

TEST(Transport, TcpClientReconnectsAfterTheServerDropsIt) {
  constexpr uint16_t kPort = 14791;
  TransportOptions o;
  o.backoff_initial = 20ms;
  o.backoff_max = 200ms;
  auto t = open_transport(parse_url("tcp://127.0.0.1:" + std::to_string(kPort)), o);
  uint8_t b[16];
  // Nothing listening yet: refused, counted, no throw.
  (void)t->read(b, sizeof b, 10ms);
  EXPECT_FALSE(t->connected());
  EXPECT_GE(t->stats().connect_failures, 1u);

  Listener server(kPort);
  int c = server.accept_while(*t);
  ASSERT_GE(c, 0);
  ASSERT_EQ(::write(c, "hello", 5), 5);
  EXPECT_EQ(read_some(*t, 5), "hello");
  ASSERT_TRUE(t->write(reinterpret_cast<const uint8_t*>("up"), 2));
  char up[2];
  ASSERT_EQ(::read(c, up, 2), 2);
  EXPECT_EQ(std::string(up, 2), "up");

  ::close(c);  // the server drops the connection
  c = server.accept_while(*t);
  ASSERT_GE(c, 0);
  EXPECT_EQ(t->stats().disconnects, 1u);
  EXPECT_EQ(t->stats().connects, 2u);
  ASSERT_EQ(::write(c, "again", 5), 5);
  EXPECT_EQ(read_some(*t, 5), "again");
  ::close(c);
}

// A "USB serial device" whose path comes and goes: a symlink to a pty's slave.
struct FakeDevice {
  int master = -1;
  std::string link;
  explicit FakeDevice(std::string path) : link(std::move(path)) { plug(); }
  ~FakeDevice() { unplug(); }
  void plug() {
    int slave = -1;
    char name[128];
    if (::openpty(&master, &slave, name, nullptr, nullptr) != 0) throw std::runtime_error("openpty");
    ::close(slave);  // the transport opens it by path
    std::filesystem::remove(link);
    std::filesystem::create_symlink(name, link);
  }
  void unplug() {
    if (master >= 0) ::close(master);
    master = -1;
    std::filesystem::remove(link);
  }
};

TEST(Transport, SerialReopensWhenTheDeviceComesBack) {
  const std::string path = (std::filesystem::temp_directory_path() / ("uavloc-mav-tty-" + std::to_string(::getpid()))).string();
  FakeDevice dev(path);
  TransportOptions o;
  o.backoff_initial = 20ms;
  o.backoff_max = 100ms;
  auto t = open_transport(parse_url("serial://" + path + ":115200"), o);
  uint8_t b[16];
  (void)t->read(b, sizeof b, 10ms);
  ASSERT_TRUE(t->connected());
  ASSERT_EQ(::write(dev.master, "abc", 3), 3);
  EXPECT_EQ(read_some(*t, 3), "abc");

  dev.unplug();  // USB unplug: the tty hangs up, the path disappears
  const auto deadline = Clock::now() + 10s;
  while (t->connected() && Clock::now() < deadline) (void)t->read(b, sizeof b, 20ms);
  EXPECT_FALSE(t->connected());
  EXPECT_EQ(t->stats().disconnects, 1u);
  (void)t->read(b, sizeof b, 50ms);  // reopen attempts fail while it is gone
  EXPECT_FALSE(t->connected());

  dev.plug();
  while (!t->connected() && Clock::now() < deadline + 10s) (void)t->read(b, sizeof b, 20ms);
  ASSERT_TRUE(t->connected());
  EXPECT_EQ(t->stats().connects, 2u);
  ASSERT_EQ(::write(dev.master, "xyz", 3), 3);
  EXPECT_EQ(read_some(*t, 3), "xyz");
}

}  // namespace
}  // namespace uavloc::mav
