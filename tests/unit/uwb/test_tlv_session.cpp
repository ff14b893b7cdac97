// TLV and auto sessions over a real pseudo-terminal against the simulated tag (and against a raw
// pty where the test plays the device byte by byte): polling into Epochs, repeats, error codes,
// timeouts, garbage mid-stream, a module left in its shell, a reset, a boot banner, auto-probing,
// and DeviceLink in TLV mode across a device that vanishes and returns.
#include <gtest/gtest.h>
#include <poll.h>
#include <unistd.h>

#include <cmath>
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

std::vector<AnchorRange> epoch_ranges(int k) {
  std::vector<AnchorRange> r;
  for (int a = 0; a < 1 + k % 4; ++a) {
    r.push_back({static_cast<uint16_t>(0x1A01 + a), 1.0 + k * 0.7311 + a * 10.0});
  }
  return r;
}

// What TLV carries: millimetres, quality 100.
std::vector<Range> expected_tlv(const std::vector<AnchorRange>& in) {
  std::vector<Range> out;
  for (const auto& a : in) out.push_back({a.address, std::round(a.distance_m * 1000) / 1000, 100});
  return out;
}

bool same(const std::vector<Range>& got, const std::vector<Range>& want) {
  if (got.size() != want.size()) return false;
  for (size_t i = 0; i < got.size(); ++i) {
    if (got[i].address != want[i].address || std::abs(got[i].distance_m - want[i].distance_m) > 1e-9 ||
        got[i].quality != want[i].quality) {
      return false;
    }
  }
  return true;
}

void drain(int fd, Session& s, const Clock& clock) {
  pollfd p{fd, POLLIN, 0};
  if (::poll(&p, 1, 2) <= 0) return;
  char buf[4096];
  const ssize_t n = ::read(fd, buf, sizeof buf);
  if (n > 0) s.on_bytes(std::string_view(buf, static_cast<size_t>(n)), clock.now_ns());
}

SessionOptions fast_tlv() {
  SessionOptions o;
  o.poll_period = 5ms;
  o.response_timeout = 200ms;
  o.probe_timeout = 300ms;
  return o;
}

// Sends epoch k once the tag has been polled since epoch k-1 was emitted, so that every epoch is
// answered at least once; returns the expected ranges of every epoch sent.
struct EpochFeeder {
  explicit EpochFeeder(ShellTag& t) : tag(t) {}
  ShellTag& tag;
  int sent = 0;
  uint64_t polls_at_emit = 0;
  std::vector<std::vector<Range>> expected;
  void step(int limit) {
    if (sent < limit && (sent == 0 || tag.tlv_requests() >= polls_at_emit + 2)) {
      tag.emit_epoch(epoch_ranges(sent));
      expected.push_back(expected_tlv(epoch_ranges(sent)));
      polls_at_emit = tag.tlv_requests();
      ++sent;
    }
  }
};

TEST(TlvSession, PollsTheSimulatedTagIntoEpochsAndDropsRepeats) {
  ShellTag tag(temp_link("tlv"));
  std::string err;
  auto port = SerialPort::open(tag.link_path(), 115200, &err);
  ASSERT_TRUE(port) << err;
  StreamStats stats;
  std::vector<Epoch> got;
  const auto& clock = SystemClock::instance();
  TlvSession session(port->fd(), fast_tlv(), stats, [&](const Epoch& e, int64_t) {
    if (!e.ranges.empty()) got.push_back(e);  // before the first epoch the tag has no anchor
  });
  session.start(clock.now_ns());
  EpochFeeder feed{tag};
  constexpr int kEpochs = 30;
  ASSERT_TRUE(pump_until([&] { return got.size() >= static_cast<size_t>(kEpochs); }, [&] {
    tag.poll_input();
    feed.step(kEpochs);
    drain(port->fd(), session, clock);
    session.on_tick(clock.now_ns());
  })) << "got " << got.size();
  EXPECT_TRUE(session.streaming());
  EXPECT_FALSE(tag.in_shell());
  for (int k = 0; k < kEpochs; ++k) {
    SCOPED_TRACE(k);
    EXPECT_EQ(got[k].format, Format::kTlv);
    EXPECT_TRUE(same(got[k].ranges, feed.expected[k]));
  }
  EXPECT_GT(stats.tlv_repeats, 0u);  // polled at least twice per epoch
  EXPECT_EQ(stats.epochs, static_cast<uint64_t>(kEpochs) + 1);  // + the empty one before epoch 0
  EXPECT_GE(stats.tlv_requests, stats.epochs + stats.tlv_repeats);
  for (size_t e = 0; e < kParseErrorCount; ++e) EXPECT_EQ(stats.parse[e], 0u) << e;
  session.stop();
  EXPECT_FALSE(session.streaming());
}

TEST(TlvSession, GarbageMidStreamThenValidResponsesStillArrive) {
  ShellTag tag(temp_link("tlvgarbage"));
  std::string err;
  auto port = SerialPort::open(tag.link_path(), 115200, &err);
  ASSERT_TRUE(port) << err;
  StreamStats stats;
  std::vector<Epoch> got;
  const auto& clock = SystemClock::instance();
  TlvSession session(port->fd(), fast_tlv(), stats, [&](const Epoch& e, int64_t) {
    if (!e.ranges.empty()) got.push_back(e);  // before the first epoch the tag has no anchor
  });
  session.start(clock.now_ns());
  EpochFeeder feed{tag};
  int injected = 0;
  ASSERT_TRUE(pump_until([&] { return got.size() >= 20u; }, [&] {
    tag.poll_input();
    if (feed.sent == 10 && injected == 0) {
      // Noise on the line, a frame cut short, another status-like start.
      tag.inject(std::string("\xFF\xFE\x00\x40\x02", 5));
      tag.inject(sim::format_loc_get({{0x7777, 1.0}}).substr(0, 12));
      injected = 1;
    }
    feed.step(20);
    drain(port->fd(), session, clock);
    session.on_tick(clock.now_ns());
  })) << "got " << got.size();
  // Every epoch after the garbage is intact and in order.
  size_t k = 0;
  for (const auto& e : got) {
    while (k < feed.expected.size() && !same(e.ranges, feed.expected[k])) ++k;
    ASSERT_LT(k, feed.expected.size()) << "an epoch that was never sent";
  }
  EXPECT_TRUE(same(got.back().ranges, feed.expected[19]));
  uint64_t errors = 0;
  for (size_t e = 0; e < kParseErrorCount; ++e) errors += stats.parse[e];
  EXPECT_GT(errors, 0u);
}

// The test is the device: it answers each request from a script.
TEST(TlvSession, CountsErrorCodesTimeoutsAndTruncation) {
  testing::PtyPair pty;
  std::string err;
  auto port = SerialPort::open(pty.slave_path(), 115200, &err);
  ASSERT_TRUE(port) << err;
  FakeClock clock;
  StreamStats stats;
  std::vector<Epoch> got;
  SessionOptions opt;
  opt.poll_period = 50ms;
  opt.response_timeout = 200ms;
  TlvSession session(port->fd(), opt, stats, [&](const Epoch& e, int64_t) { got.push_back(e); });
  const auto request = [&] {
    return testing::read_until(pty.master(), nullptr, [](const std::string& s) { return s.size() >= 2; });
  };
  const auto answer = [&](const std::string& bytes) {
    ASSERT_TRUE(write_all(pty.master(), bytes));
    ASSERT_TRUE(pump_until([&] { return !session.streaming() || true; }, [] {}));
    for (int i = 0; i < 20; ++i) drain(port->fd(), session, clock);
  };
  session.start(clock.now_ns());
  ASSERT_EQ(request(), std::string("\x0C\x00", 2));
  answer(std::string("\x40\x01\x04", 3));  // busy
  EXPECT_EQ(stats.tlv_status[4], 1u);
  EXPECT_TRUE(session.streaming());

  clock.advance(50ms);
  session.on_tick(clock.now_ns());
  ASSERT_EQ(request(), std::string("\x0C\x00", 2));
  answer(sim::format_loc_get({{0x1A01, 2.5}}).substr(0, 25));  // cut short, then silence
  clock.advance(199ms);
  session.on_tick(clock.now_ns());
  EXPECT_EQ(stats.tlv_timeouts, 0u);
  clock.advance(1ms);
  session.on_tick(clock.now_ns());  // timeout: partial dropped, next request sent
  EXPECT_EQ(stats.tlv_timeouts, 1u);
  EXPECT_EQ(stats.parse_errors(ParseError::kTruncated), 1u);
  ASSERT_EQ(request(), std::string("\x0C\x00", 2));
  answer(sim::format_loc_get({{0x1A01, 2.5}}));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(same(got[0].ranges, {{0x1A01, 2.5, 100}}));
  EXPECT_EQ(stats.tlv_requests, 3u);
}

TEST(TlvSession, BringsAModuleLeftInItsShellBackToTlv) {
  ShellTag tag(temp_link("tlvshell"));
  std::string err;
  auto port = SerialPort::open(tag.link_path(), 115200, &err);
  ASSERT_TRUE(port) << err;
  // Leave the module streaming lec, as a crashed shell-mode gateway would.
  ASSERT_TRUE(write_all(port->fd(), "\r\r"));
  ASSERT_TRUE(pump_until([&] { return tag.in_shell(); }, [&] { tag.poll_input(); }));
  ASSERT_TRUE(write_all(port->fd(), "lec\r"));
  ASSERT_TRUE(pump_until([&] { return tag.lec_streaming(); }, [&] { tag.poll_input(); }));
  tag.emit_epoch(epoch_ranges(1));

  StreamStats stats;
  std::vector<Epoch> got;
  const auto& clock = SystemClock::instance();
  TlvSession session(port->fd(), fast_tlv(), stats, [&](const Epoch& e, int64_t) {
    if (!e.ranges.empty()) got.push_back(e);  // before the first epoch the tag has no anchor
  });
  session.start(clock.now_ns());
  EpochFeeder feed{tag};
  ASSERT_TRUE(pump_until([&] { return got.size() >= 3u; }, [&] {
    tag.poll_input();
    if (tag.lec_streaming()) tag.emit_epoch(epoch_ranges(1));  // lec lines keep coming meanwhile
    if (!tag.in_shell()) feed.step(3);
    drain(port->fd(), session, clock);
    session.on_tick(clock.now_ns());
  }, 15s)) << "got " << got.size() << ", bytes " << stats.bytes << ", in shell " << tag.in_shell()
             << ", streaming " << tag.lec_streaming() << ", written " << tag.lines_written();
  EXPECT_FALSE(tag.in_shell());
  EXPECT_TRUE(same(got.back().ranges, feed.expected.back()));
}

TEST(TlvSession, RidesOutAResetAndCountsABootBanner) {
  ShellTag tag(temp_link("tlvreset"));
  std::string err;
  auto port = SerialPort::open(tag.link_path(), 115200, &err);
  ASSERT_TRUE(port) << err;
  StreamStats stats;
  std::vector<Epoch> got;
  const auto& clock = SystemClock::instance();
  TlvSession session(port->fd(), fast_tlv(), stats, [&](const Epoch& e, int64_t) {
    if (!e.ranges.empty()) got.push_back(e);  // before the first epoch the tag has no anchor
  });
  session.start(clock.now_ns());
  EpochFeeder feed{tag};
  const auto step = [&](int limit) {
    tag.poll_input();
    feed.step(limit);
    drain(port->fd(), session, clock);
    session.on_tick(clock.now_ns());
  };
  ASSERT_TRUE(pump_until([&] { return got.size() >= 5u; }, [&] { step(5); }));
  tag.reset();
  tag.inject("\r\nDWM1001 TWR Real Time Location System\r\n");
  feed.polls_at_emit = tag.tlv_requests();
  ASSERT_TRUE(pump_until([&] { return got.size() >= 10u; }, [&] { step(10); })) << got.size();
  EXPECT_EQ(stats.device_resets, 1u);
  EXPECT_TRUE(same(got.back().ranges, feed.expected.back()));
}

TEST(ShellSession, ABootBannerMidStreamReentersTheShell) {
  ShellTag tag(temp_link("banner"));
  std::string err;
  auto port = SerialPort::open(tag.link_path(), 115200, &err);
  ASSERT_TRUE(port) << err;
  StreamStats stats;
  std::vector<Epoch> got;
  const auto& clock = SystemClock::instance();
  ShellSession session(port->fd(), SessionOptions{}, stats, [&](const Epoch& e, int64_t) { got.push_back(e); });
  session.start(clock.now_ns());
  int sent = 0;
  const auto step = [&] {
    tag.poll_input();
    if (tag.lec_streaming() && sent < 40) tag.emit_epoch(epoch_ranges(sent++));
    drain(port->fd(), session, clock);
    session.on_tick(clock.now_ns());
  };
  ASSERT_TRUE(pump_until([&] { return got.size() >= 5u; }, step));
  // The module reboots into its shell: banner and prompt, no stream.
  tag.reset();
  ASSERT_TRUE(write_all(tag.master_fd(), ""));
  {
    // Put the simulated module into its shell the way a reboot into the shell would look.
    const int fd2 = ::open(tag.slave_path().c_str(), O_RDWR | O_NOCTTY);
    ASSERT_GE(fd2, 0);
    ASSERT_TRUE(write_all(fd2, "\r\r"));  // the tag prints its banner and prompt to the host
    ::close(fd2);
  }
  const size_t before = got.size();
  ASSERT_TRUE(pump_until([&] { return got.size() >= before + 5; }, step)) << got.size();
  EXPECT_EQ(stats.device_resets, 1u);
  EXPECT_EQ(stats.handshakes, 2u);
  EXPECT_EQ(stats.stream_restarts, 0u);  // seen at once, not after the idle timeout
}

TEST(AutoSession, PicksTlvWhenTheModuleAnswersTheProbe) {
  ShellTag tag(temp_link("autotlv"));
  std::string err;
  auto port = SerialPort::open(tag.link_path(), 115200, &err);
  ASSERT_TRUE(port) << err;
  StreamStats stats;
  std::vector<Epoch> got;
  const auto& clock = SystemClock::instance();
  AutoSession session(port->fd(), fast_tlv(), stats, [&](const Epoch& e, int64_t) {
    if (!e.ranges.empty()) got.push_back(e);
  });
  session.start(clock.now_ns());
  EpochFeeder feed{tag};
  ASSERT_TRUE(pump_until([&] { return got.size() >= 5u; }, [&] {
    tag.poll_input();
    feed.step(5);
    drain(port->fd(), session, clock);
    session.on_tick(clock.now_ns());
  }));
  EXPECT_EQ(session.detected(), Mode::kTlv);
  EXPECT_EQ(got[0].format, Format::kTlv);
  EXPECT_FALSE(tag.in_shell());
}

TEST(AutoSession, FallsBackToTheShellWithoutATlvAnswer) {
  ShellTag tag(temp_link("autoshell"));
  std::string err;
  auto port = SerialPort::open(tag.link_path(), 115200, &err);
  ASSERT_TRUE(port) << err;
  // The module is in its shell (idle): the probe's bytes are no command, nothing answers them.
  ASSERT_TRUE(write_all(port->fd(), "\r\r"));
  ASSERT_TRUE(pump_until([&] { return tag.in_shell(); }, [&] { tag.poll_input(); }));
  (void)testing::read_until(port->fd(), &tag, [](const std::string& s) {
    return s.size() >= 5 && s.substr(s.size() - 5) == "dwm> ";
  });
  StreamStats stats;
  std::vector<Epoch> got;
  const auto& clock = SystemClock::instance();
  AutoSession session(port->fd(), fast_tlv(), stats, [&](const Epoch& e, int64_t) {
    if (!e.ranges.empty()) got.push_back(e);
  });
  session.start(clock.now_ns());
  int sent = 0;
  ASSERT_TRUE(pump_until([&] { return got.size() >= 5u; }, [&] {
    tag.poll_input();
    if (tag.lec_streaming() && sent < 10) tag.emit_epoch(epoch_ranges(sent++));
    drain(port->fd(), session, clock);
    session.on_tick(clock.now_ns());
  }));
  EXPECT_EQ(session.detected(), Mode::kShell);
  EXPECT_EQ(got[0].format, Format::kLec);
  session.stop();
  EXPECT_TRUE(pump_until([&] { return !tag.in_shell(); }, [&] {
    tag.poll_input();
    drain(port->fd(), session, clock);
  }));
}

TEST(DeviceLink, TlvModeAcrossADeviceThatVanishesAndReturns) {
  const std::string link = temp_link("tlvlink");
  ::unlink(link.c_str());
  LinkOptions lo;
  lo.device = link;
  lo.mode = Mode::kTlv;
  lo.poll_period = 10ms;
  lo.session = fast_tlv();
  StreamStats stats;
  std::mutex mu;
  std::vector<Epoch> got;
  DeviceLink dev(lo, SystemClock::instance(), stats, [&](const Epoch& e, int64_t) {
    std::lock_guard lock(mu);
    if (!e.ranges.empty()) got.push_back(e);
  });
  std::atomic<bool> stop{false};
  std::thread io([&] { dev.run([&] { return stop.load(); }); });
  const auto received = [&] {
    std::lock_guard lock(mu);
    return got.size();
  };
  const auto idle = [] { std::this_thread::sleep_for(2ms); };
  int k = 0;
  {
    auto tag = std::make_unique<ShellTag>(link);
    uint64_t polls = 0;
    ASSERT_TRUE(pump_until([&] { return received() >= 5; }, [&] {
      tag->poll_input();
      if (tag->tlv_requests() >= polls + 2) {
        tag->emit_epoch(epoch_ranges(k++));
        polls = tag->tlv_requests();
      }
      idle();
    }));
    EXPECT_EQ(dev.state(), DeviceLink::State::kStreaming);
  }  // the tag vanishes
  EXPECT_TRUE(pump_until([&] { return stats.disconnects >= 1; }, idle));
  std::this_thread::sleep_for(100ms);  // a gap the health must show
  ShellTag tag(link);
  const size_t before = received();
  uint64_t polls = 0;
  ASSERT_TRUE(pump_until([&] { return received() >= before + 5; }, [&] {
    tag.poll_input();
    if (tag.tlv_requests() >= polls + 2) {
      tag.emit_epoch(epoch_ranges(k++));
      polls = tag.tlv_requests();
    }
    idle();
  }));
  EXPECT_EQ(stats.reconnects, 1u);
  EXPECT_TRUE(pump_until([&] { return stats.gap_ms >= 100; }, idle)) << stats.gap_ms;
  EXPECT_NE(dev.last_error().find("streaming again after"), std::string::npos) << dev.last_error();
  stop = true;
  io.join();
  EXPECT_FALSE(tag.in_shell());
}

}  // namespace
}  // namespace uavloc::uwb
