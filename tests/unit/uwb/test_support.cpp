// Pure helpers: rate-limited reporting, reconnect backoff, address mapping, counter names.
#include <gtest/gtest.h>

#include <set>

#include "uavloc/runtime/clock.hpp"
#include "uavloc/runtime/topics.hpp"
#include "uavloc/uwb/device_link.hpp"
#include "uavloc/uwb/range_mapper.hpp"
#include "uavloc/uwb/serial_port.hpp"
#include "uavloc/uwb/session.hpp"

namespace uavloc::uwb {
namespace {

using namespace std::chrono_literals;

TEST(RateLimiter, OnePerPeriodPerKeyWithTheCount) {
  FakeClock clock;
  RateLimiter lim(kNsPerSec);
  EXPECT_EQ(lim.hit(0, clock.now_ns()), 1u);  // first occurrence reported at once
  EXPECT_EQ(lim.hit(0, clock.now_ns()), 0u);
  EXPECT_EQ(lim.hit(1, clock.now_ns()), 1u);  // other keys are independent
  clock.advance(500ms);
  EXPECT_EQ(lim.hit(0, clock.now_ns()), 0u);
  clock.advance(500ms);
  EXPECT_EQ(lim.hit(0, clock.now_ns()), 3u);  // the two suppressed ones and this one
  EXPECT_EQ(lim.hit(0, clock.now_ns()), 0u);
}

TEST(Backoff, DoublesUpToTheCapAndResets) {
  Backoff b(100ms, 2000ms);
  std::vector<long> got;
  for (int i = 0; i < 7; ++i) got.push_back(static_cast<long>(b.next().count()));
  EXPECT_EQ(got, (std::vector<long>{100, 200, 400, 800, 1600, 2000, 2000}));
  b.reset();
  EXPECT_EQ(b.next(), 100ms);
}

TEST(RangeMapper, MapsKnownAddressesStampsAndSequences) {
  RangeMapper m({{0x1A01, "GD1"}, {0x1A02, "GD2"}}, 25'000'000);
  Epoch e;
  e.format = Format::kLec;
  e.ranges = {{0x1A01, 3.44, {}}, {0x7777, 1.0, {}}, {0x1A02, 5.5, {}}};
  const auto out = m.map(e, 1'000'000'000);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].gd_id, "GD1");
  EXPECT_EQ(out[0].stamp_ns, 975'000'000);
  EXPECT_DOUBLE_EQ(out[0].slant_m, 3.44);
  EXPECT_EQ(out[0].quality, 100);  // lec carries no quality
  EXPECT_EQ(out[0].seq, 0u);
  EXPECT_EQ(out[0].uwb_address, 0x1A01);
  EXPECT_EQ(out[0].source, "lec");
  EXPECT_EQ(out[1].gd_id, "GD2");
  EXPECT_EQ(out[1].seq, 1u);
  EXPECT_EQ(m.unknown_addresses(), 1u);

  Epoch lines;
  lines.format = Format::kLines;
  lines.ranges = {{0x1A02, 2.0, 40}};
  const auto more = m.map(lines, 2'000'000'000);
  ASSERT_EQ(more.size(), 1u);
  EXPECT_EQ(more[0].seq, 2u);  // counts every mapped sample, across epochs
  EXPECT_EQ(more[0].quality, 40);
  EXPECT_EQ(more[0].source, "lines");
  EXPECT_EQ(m.mapped(), 3u);
}

TEST(StreamStats, CounterNamesAreStableAndUnique) {
  StreamStats s;
  s.parse[static_cast<size_t>(ParseError::kGlued)] = 3;
  s.reconnects = 2;
  s.clock_locks = 3;
  s.clock_refits = 1;
  s.clock_stamps = 4;
  s.clock_abs_corr_us = 10;
  const auto names_of = [&](Mode m) {
    std::set<std::string> names;
    s.for_each(m, [&](const std::string& n, uint64_t) {
      EXPECT_TRUE(names.insert(n).second) << n;
      EXPECT_LE(n.size(), 31u) << n;  // ServiceHealth counter names are string<31>
    });
    // With the gateway's own counters and the runtime's three DDS ones, within the IDL bound.
    EXPECT_LE(names.size() + 5, kMaxHealthCounters) << to_string(m);
    return names;
  };
  std::map<std::string, uint64_t> values;
  s.for_each(Mode::kTlv, [&](const std::string& n, uint64_t v) { values[n] = v; });
  const auto tlv_names = names_of(Mode::kTlv);
  for (const char* n : {"bytes", "ranges", "rejected", "reconnects", "parse_truncated", "parse_glued",
                        "parse_bad_number", "parse_bad_count", "parse_not_a_record", "tlv_requests",
                        "tlv_timeouts", "tlv_repeats", "tlv_err_busy", "tlv_err_other", "gap_ms",
                        "device_resets", "clock_locked", "clock_relocks", "clock_corr_us"}) {
    EXPECT_TRUE(tlv_names.count(n)) << n;
  }
  EXPECT_EQ(values["parse_glued"], 3u);
  EXPECT_EQ(values["reconnects"], 2u);
  EXPECT_EQ(values["clock_relocks"], 3u);  // 2 locks after the first + 1 refit
  EXPECT_EQ(values["clock_corr_us"], 2u);  // mean over 4 stamps
  // Per mode: only what the mode can produce.
  const auto shell_names = names_of(Mode::kShell);
  EXPECT_FALSE(tlv_names.count("handshakes"));
  EXPECT_TRUE(shell_names.count("handshakes"));
  EXPECT_TRUE(shell_names.count("lines"));
  EXPECT_TRUE(shell_names.count("clock_locked"));
  EXPECT_FALSE(shell_names.count("tlv_requests"));
  // Auto: while probing, the common counters and the probe's; then the detected mode's.
  const auto probing = names_of(Mode::kAuto);
  EXPECT_TRUE(probing.count("tlv_requests"));
  EXPECT_TRUE(probing.count("bytes"));
  EXPECT_FALSE(probing.count("handshakes"));
  EXPECT_FALSE(probing.count("tlv_repeats"));
  s.detected = Mode::kShell;
  const auto auto_shell = names_of(Mode::kAuto);
  EXPECT_TRUE(auto_shell.count("handshakes"));
  EXPECT_TRUE(auto_shell.count("tlv_requests"));
  EXPECT_FALSE(auto_shell.count("tlv_repeats"));
  for (const auto& n : probing) EXPECT_TRUE(auto_shell.count(n)) << n;  // Health keeps old names
  s.detected = Mode::kTlv;
  EXPECT_EQ(names_of(Mode::kAuto), tlv_names);
  for (const auto& n : probing) EXPECT_TRUE(tlv_names.count(n)) << n;
}

TEST(StreamStats, StatusCodesAreCountedByCode) {
  StreamStats s;
  s.count_status(4);
  s.count_status(4);
  s.count_status(1);
  s.count_status(200);
  std::map<std::string, uint64_t> v;
  s.for_each(Mode::kTlv, [&](const std::string& n, uint64_t x) { v[n] = x; });
  EXPECT_EQ(v["tlv_err_busy"], 2u);
  EXPECT_EQ(v["tlv_err_unknown_cmd"], 1u);
  EXPECT_EQ(v["tlv_err_other"], 1u);
  EXPECT_EQ(v["tlv_err_internal"], 0u);
}

TEST(DefaultLatency, FollowsTheModeTheBaudAndThePollRate) {
  // shell: 3 ms LE + 150 bytes at 11520 bytes/s.
  EXPECT_NEAR(default_latency_ms(Mode::kShell, 115200, 20), 3.0 + 150 * 10000.0 / 115200, 1e-9);
  // tlv: 3 ms + the 2-byte request; the poll rate does not enter (TlvSession stamps the epoch).
  EXPECT_NEAR(default_latency_ms(Mode::kTlv, 115200, 20), 3.0 + 2 * 10000.0 / 115200, 1e-9);
  EXPECT_NEAR(default_latency_ms(Mode::kTlv, 115200, 2), 3.0 + 2 * 10000.0 / 115200, 1e-9);
  EXPECT_GT(default_latency_ms(Mode::kShell, 9600, 20), default_latency_ms(Mode::kShell, 115200, 20));
}

TEST(RangeMapper, PublishesUnknownAddressesOnlyWhenAllowed) {
  Epoch e;
  e.format = Format::kTlv;
  e.ranges = {{0x1A0B, 3.0, 80}, {0x1A01, 4.0, 90}};
  RangeMapper strict({{0x1A01, "GD1"}}, 0);
  ASSERT_EQ(strict.map(e, 10).size(), 1u);
  EXPECT_EQ(strict.unknown_addresses(), 1u);
  RangeMapper open({{0x1A01, "GD1"}}, 0, true);
  const auto out = open.map(e, 10);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].gd_id, "uwb-1A0B");
  EXPECT_EQ(out[0].quality, 80);
  EXPECT_EQ(out[0].source, "tlv");
  EXPECT_EQ(out[1].gd_id, "GD1");
  EXPECT_EQ(open.unknown_addresses(), 1u);
  EXPECT_EQ(open.mapped(), 2u);
}

TEST(Modes, NamesRoundTrip) {
  EXPECT_EQ(parse_mode("shell"), Mode::kShell);
  EXPECT_EQ(parse_mode("lines"), Mode::kLines);
  EXPECT_EQ(parse_mode("tlv"), Mode::kTlv);
  EXPECT_EQ(parse_mode("auto"), Mode::kAuto);
  EXPECT_FALSE(parse_mode("binary"));
  EXPECT_EQ(to_string(Mode::kShell), "shell");
  EXPECT_EQ(to_string(Mode::kTlv), "tlv");
}

TEST(SerialPort, ReportsAMissingDeviceAndBadBauds) {
  std::string err;
  EXPECT_FALSE(SerialPort::open("/nonexistent/ttyUWB", 115200, &err));
  EXPECT_NE(err.find("/nonexistent/ttyUWB"), std::string::npos);
  EXPECT_NE(err.find("No such file"), std::string::npos);
  EXPECT_FALSE(SerialPort::open("/dev/null", 115200, &err));  // not a terminal
  EXPECT_NE(err.find("not a serial device"), std::string::npos);
  EXPECT_FALSE(SerialPort::open("/dev/null", 12345, &err));
  EXPECT_NE(err.find("unsupported baud"), std::string::npos);
  EXPECT_TRUE(is_supported_baud(115200));
  EXPECT_TRUE(is_supported_baud(921600));
  EXPECT_FALSE(is_supported_baud(0));
}

}  // namespace
}  // namespace uavloc::uwb
