// The gateway's device side against the simulated tag over a real pseudo-terminal: ShellSession
// driven by hand (one thread, deterministic), then DeviceLink on its own thread with the tag
// appearing late, vanishing and coming back.
#include <gtest/gtest.h>
#include <poll.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <thread>

#include "test_helpers.hpp"
#include "uavloc/runtime/clock.hpp"
#include "uavloc/uwb/device_link.hpp"
#include "uavloc/uwb/serial_port.hpp"
#include "uavloc/uwb/session.hpp"
#include "uwb_tag.hpp"

namespace uavloc::uwb {
namespace {

using namespace std::chrono_literals;
using sim::AnchorRange;
using sim::ShellTag;
using testing::pump_until;
using testing::temp_link;

// Epoch k of the test stream: up to four anchors, distances with more than two decimals.
std::vector<AnchorRange> epoch_ranges(int k) {
  std::vector<AnchorRange> r;
  for (int a = 0; a < 1 + k % 4; ++a) {
    r.push_back({static_cast<uint16_t>(0x1A01 + a), 1.0 + k * 0.731 + a * 10.0 + 0.004});
  }
  return r;
}

// What the gateway must read back: the distance as the tag prints it, with two decimals.
std::vector<Range> expected_ranges(const std::vector<AnchorRange>& in) {
  std::vector<Range> out;
  for (const auto& a : in) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", a.distance_m);
    out.push_back({a.address, std::strtod(buf, nullptr), {}});
  }
  return out;
}

// Reads whatever is available on fd into the session (non-blocking).
void drain(int fd, Session& s, const Clock& clock) {
  pollfd p{fd, POLLIN, 0};
  if (::poll(&p, 1, 5) <= 0) return;
  char buf[4096];
  const ssize_t n = ::read(fd, buf, sizeof buf);
  if (n > 0) s.on_bytes(std::string_view(buf, static_cast<size_t>(n)), clock.now_ns());
}

void expect_same(const std::vector<Range>& got, const std::vector<Range>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].address, want[i].address);
    EXPECT_NEAR(got[i].distance_m, want[i].distance_m, 1e-9);
    EXPECT_FALSE(got[i].quality);
  }
}

TEST(ShellSession, HandshakeStreamAndStopAgainstTheSimulatedTag) {
  ShellTag tag(temp_link("session"));
  std::string err;
  auto port = SerialPort::open(tag.link_path(), 115200, &err);
  ASSERT_TRUE(port) << err;
  StreamStats stats;
  std::vector<Epoch> got;
  std::vector<int64_t> arrivals;
  ShellSession session(port->fd(), SessionOptions{}, stats, [&](const Epoch& e, int64_t t) {
    got.push_back(e);
    arrivals.push_back(t);
  });
  const auto& clock = SystemClock::instance();
  const int64_t t0 = clock.now_ns();
  session.start(clock.now_ns());
  EXPECT_EQ(session.state(), ShellSession::State::kHandshake);

  constexpr int kEpochs = 40;
  int sent = 0;
  ASSERT_TRUE(pump_until([&] { return got.size() >= static_cast<size_t>(kEpochs); }, [&] {
    tag.poll_input();
    if (tag.streaming() && sent < kEpochs) tag.emit_epoch(epoch_ranges(sent++));
    drain(port->fd(), session, clock);
    session.on_tick(clock.now_ns());
  })) << "got " << got.size() << " epochs";
  EXPECT_EQ(session.state(), ShellSession::State::kStreaming);
  ASSERT_EQ(got.size(), static_cast<size_t>(kEpochs));
  for (int k = 0; k < kEpochs; ++k) {
    SCOPED_TRACE(k);
    EXPECT_EQ(got[k].format, Format::kLec);
    expect_same(got[k].ranges, expected_ranges(epoch_ranges(k)));
    EXPECT_GE(arrivals[k], t0);
  }
  EXPECT_EQ(stats.handshakes, 1u);
  EXPECT_EQ(stats.handshake_retries, 0u);
  for (size_t e = 0; e < kParseErrorCount; ++e) EXPECT_EQ(stats.parse[e], 0u) << e;
  EXPECT_EQ(stats.epochs, static_cast<uint64_t>(kEpochs));
  EXPECT_GT(stats.bytes, 0u);

  // Stop: the stream ends and the module is back in TLV mode.
  session.stop();
  EXPECT_EQ(session.state(), ShellSession::State::kStopped);
  EXPECT_TRUE(pump_until([&] { return !tag.in_shell(); }, [&] {
    tag.poll_input();
    drain(port->fd(), session, clock);
  }));
  EXPECT_FALSE(tag.streaming());
}

TEST(ShellSession, RetriesTheHandshakeAfterTheTimeout) {
  // The tag is not polled at first: nobody answers. Its master shows what the session wrote.
  ShellTag tag(temp_link("retry"));
  std::string err;
  auto port = SerialPort::open(tag.link_path(), 115200, &err);
  ASSERT_TRUE(port) << err;
  FakeClock clock;
  StreamStats stats;
  SessionOptions opt;
  opt.handshake_timeout = 2000ms;
  ShellSession session(port->fd(), opt, stats, nullptr);
  session.start(clock.now_ns());
  const auto written = [&](size_t n) {
    return testing::read_until(tag.master_fd(), nullptr, [n](const std::string& s) { return s.size() >= n; });
  };
  EXPECT_EQ(written(2), "\r\r");
  clock.advance(1999ms);
  session.on_tick(clock.now_ns());
  EXPECT_EQ(stats.handshake_retries, 0u);
  clock.advance(1ms);
  session.on_tick(clock.now_ns());
  EXPECT_EQ(stats.handshake_retries, 1u);
  EXPECT_EQ(written(2), "\r\r");
  EXPECT_EQ(session.state(), ShellSession::State::kHandshake);
}

TEST(ShellSession, RestartsASilentStream) {
  ShellTag tag(temp_link("idle"));
  std::string err;
  auto port = SerialPort::open(tag.link_path(), 115200, &err);
  ASSERT_TRUE(port) << err;
  FakeClock clock;
  StreamStats stats;
  SessionOptions opt;
  opt.stream_idle_timeout = 5000ms;
  size_t epochs = 0;
  ShellSession session(port->fd(), opt, stats, [&](const Epoch&, int64_t) { ++epochs; });
  session.start(clock.now_ns());
  const auto step = [&] {
    tag.poll_input();
    drain(port->fd(), session, clock);
  };
  ASSERT_TRUE(pump_until([&] { return session.streaming() && tag.streaming(); }, step));
  // Let the echo and prompt arrive, so that silence really is silence.
  tag.emit_epoch({{0x1A01, 1.0}});
  ASSERT_TRUE(pump_until([&] { return epochs == 1; }, step));

  clock.advance(4999ms);
  session.on_tick(clock.now_ns());
  EXPECT_TRUE(session.streaming());
  clock.advance(1ms);
  session.on_tick(clock.now_ns());
  EXPECT_EQ(stats.stream_restarts, 1u);
  EXPECT_EQ(session.state(), ShellSession::State::kHandshake);
  // The tag stops on the first CR and prompts; the session streams again.
  ASSERT_TRUE(pump_until([&] { return session.streaming() && tag.streaming(); }, step));
  EXPECT_EQ(stats.handshakes, 2u);
  tag.emit_epoch({{0x1A02, 2.0}});
  EXPECT_TRUE(pump_until([&] { return epochs == 2; }, step));
}

TEST(LinesSession, ParsesPlainLinesWithoutHandshake) {
  testing::PtyPair pty;
  std::string err;
  auto port = SerialPort::open(pty.slave_path(), 115200, &err);
  ASSERT_TRUE(port) << err;
  StreamStats stats;
  std::vector<Range> got;
  SessionOptions opt;
  opt.format = Format::kLines;
  auto session = make_session(Mode::kLines, port->fd(), opt, stats,
                              [&](const Epoch& e, int64_t) { got.insert(got.end(), e.ranges.begin(), e.ranges.end()); });
  session->start(0);
  ASSERT_TRUE(write_all(pty.master(), "1A01,3.45,80\r\nnoise\r\n\r\n0x1a02,12.00\n"));
  const auto& clock = SystemClock::instance();
  ASSERT_TRUE(pump_until([&] { return got.size() >= 2; }, [&] { drain(port->fd(), *session, clock); }));
  EXPECT_EQ(got, (std::vector<Range>{{0x1A01, 3.45, 80}, {0x1A02, 12.0, {}}}));
  EXPECT_EQ(stats.parse_errors(ParseError::kNotARecord), 1u);  // "noise"; the empty line is skipped
  EXPECT_EQ(stats.lines, 4u);
}

TEST(DeviceLink, WaitsForTheDeviceReconnectsAndLeavesItInTlvMode) {
  const std::string link = temp_link("link");
  ::unlink(link.c_str());
  LinkOptions lo;
  lo.device = link;
  lo.poll_period = 20ms;
  StreamStats stats;
  std::mutex mu;
  std::vector<Epoch> got;
  DeviceLink dev(lo, SystemClock::instance(), stats, [&](const Epoch& e, int64_t) {
    std::lock_guard lock(mu);
    got.push_back(e);
  });
  std::atomic<bool> stop{false};
  std::thread io([&] { dev.run([&] { return stop.load(); }); });
  const auto received = [&] {
    std::lock_guard lock(mu);
    return got.size();
  };
  const auto idle = [] { std::this_thread::sleep_for(5ms); };

  // No device yet: the link keeps retrying.
  EXPECT_TRUE(pump_until([&] { return stats.open_failures >= 2; }, idle));
  EXPECT_EQ(dev.state(), DeviceLink::State::kWaiting);
  EXPECT_NE(dev.last_error().find("No such file"), std::string::npos) << dev.last_error();

  int sent = 0;
  {
    auto tag = std::make_unique<ShellTag>(link);
    ASSERT_TRUE(pump_until([&] { return received() >= 10; }, [&] {
      tag->poll_input();
      if (tag->streaming()) tag->emit_epoch(epoch_ranges(sent++));
      idle();
    }));
    EXPECT_EQ(dev.state(), DeviceLink::State::kStreaming);
  }  // the tag vanishes
  EXPECT_TRUE(pump_until([&] { return stats.disconnects >= 1; }, idle));
  EXPECT_EQ(stats.reconnects, 0u);

  // A new tag at the same path: reconnected, handshake again, streaming again.
  ShellTag tag(link);
  const size_t before = received();
  ASSERT_TRUE(pump_until([&] { return received() >= before + 10; }, [&] {
    tag.poll_input();
    if (tag.streaming()) tag.emit_epoch(epoch_ranges(sent++));
    idle();
  }));
  EXPECT_EQ(stats.reconnects, 1u);
  EXPECT_EQ(stats.handshakes, 2u);

  stop = true;
  io.join();
  EXPECT_EQ(dev.state(), DeviceLink::State::kStopped);
  EXPECT_TRUE(pump_until([&] { return !tag.in_shell(); }, [&] {
    tag.poll_input();
    idle();
  }));

  // Every epoch delivered is one that was sent, intact and in order (the tail of the first tag's
  // stream may be lost when it vanished).
  std::lock_guard lock(mu);
  const auto same = [](const Epoch& e, const std::vector<Range>& want) {
    if (e.ranges.size() != want.size()) return false;
    for (size_t i = 0; i < want.size(); ++i) {
      if (e.ranges[i].address != want[i].address ||
          std::abs(e.ranges[i].distance_m - want[i].distance_m) > 1e-9) {
        return false;
      }
    }
    return true;
  };
  size_t k = 0;
  for (const auto& e : got) {
    while (k < static_cast<size_t>(sent) && !same(e, expected_ranges(epoch_ranges(static_cast<int>(k))))) ++k;
    ASSERT_LT(k, static_cast<size_t>(sent)) << "an epoch that was never sent";
    ++k;
  }
}

}  // namespace
}  // namespace uavloc::uwb
