#include <gtest/gtest.h>

#include "uavloc/mavlink/time_map.hpp"

namespace uavloc::mav {
namespace {

constexpr int64_t kMs = 1'000'000;
constexpr int64_t kSec = 1'000'000'000;
// The autopilot booted at this station UTC (ns).
constexpr int64_t kBootUtc = 1'765'000'000 * kSec;

TEST(TimeMap, ArrivalBoundIsTheLeastDelayedSample) {
  BootTimeMapper m;
  EXPECT_EQ(m.source(), TimeSource::kNone);
  EXPECT_FALSE(m.to_station(0));
  EXPECT_EQ(m.map(1 * kSec, kBootUtc + 1 * kSec + 40 * kMs), kBootUtc + 1 * kSec + 40 * kMs);
  EXPECT_EQ(m.map(2 * kSec, kBootUtc + 2 * kSec + 3 * kMs), kBootUtc + 2 * kSec + 3 * kMs);
  EXPECT_EQ(m.map(3 * kSec, kBootUtc + 3 * kSec + 90 * kMs), kBootUtc + 3 * kSec + 3 * kMs);
  EXPECT_EQ(m.source(), TimeSource::kArrival);
}

TEST(TimeMap, ArrivalBoundFollowsDriftOverItsWindow) {
  BootTimeMapper::Params p;
  p.arrival_window_ns = 10 * kSec;
  BootTimeMapper m(p);
  m.map(1 * kSec, kBootUtc + 1 * kSec + 1 * kMs);  // a lucky 1 ms sample ...
  for (int s = 2; s <= 30; ++s) m.map(s * kSec, kBootUtc + s * kSec + 5 * kMs);
  // ... expired: the bound is now the 5 ms delay of the last 10 s.
  EXPECT_EQ(m.offset_ns(), kBootUtc + 5 * kMs);
}

TEST(TimeMap, SystemTimeGivesTheAutopilotUtc) {
  BootTimeMapper m;
  for (int s = 1; s <= 5; ++s) {
    const uint32_t boot_ms = static_cast<uint32_t>(s * 1000);
    // The autopilot's UTC is the station's; the frame travels 20 ms.
    m.on_system_time(static_cast<uint64_t>((kBootUtc + s * kSec) / 1000), boot_ms, kBootUtc + s * kSec + 20 * kMs);
  }
  EXPECT_EQ(m.source(), TimeSource::kSystemTime);
  EXPECT_EQ(m.offset_ns(), kBootUtc);
  // A position measured at boot 5.5 s, arriving 35 ms later, is stamped at its measurement time.
  EXPECT_EQ(m.map(5500 * kMs, kBootUtc + 5500 * kMs + 35 * kMs), kBootUtc + 5500 * kMs);
}

TEST(TimeMap, SystemTimeWithoutGpsOrDisagreeingIsNotUsed) {
  BootTimeMapper m;
  m.on_system_time(0, 1000, kBootUtc + 1 * kSec + 10 * kMs);  // no GPS time yet
  EXPECT_EQ(m.source(), TimeSource::kArrival);
  // Autopilot UTC 3 s ahead of the station: stamps would lie after their arrival.
  m.on_system_time(static_cast<uint64_t>((kBootUtc + 2 * kSec + 3 * kSec) / 1000), 2000, kBootUtc + 2 * kSec + 10 * kMs);
  EXPECT_EQ(m.source(), TimeSource::kArrival);
  EXPECT_EQ(m.offset_ns(), kBootUtc + 10 * kMs);
  EXPECT_EQ(m.stats().system_time_rejected, 2u);
}

TEST(TimeMap, TimesyncUsesTheShortestRoundTrip) {
  BootTimeMapper m;
  m.map(1 * kSec, kBootUtc + 1 * kSec + 50 * kMs);
  // Requests sent at station t, answered at boot time t - kBootUtc + asymmetry.
  auto exchange = [&](int64_t sent, int64_t up_ms, int64_t down_ms) {
    const int64_t tc1 = sent + up_ms * kMs - kBootUtc;
    m.on_timesync(sent, tc1, sent + (up_ms + down_ms) * kMs);
  };
  exchange(kBootUtc + 2 * kSec, 30, 10);  // rtt 40, error +10 ms
  exchange(kBootUtc + 3 * kSec, 2, 2);    // rtt 4, exact
  exchange(kBootUtc + 4 * kSec, 5, 45);   // rtt 50
  EXPECT_EQ(m.source(), TimeSource::kTimesync);
  EXPECT_EQ(m.offset_ns(), kBootUtc);
  m.on_timesync(kBootUtc + 5 * kSec, 5 * kSec, kBootUtc + 4 * kSec);  // negative rtt: rejected
  EXPECT_EQ(m.stats().timesync_rejected, 1u);
  EXPECT_EQ(m.stats().timesync_samples, 3u);
}

TEST(TimeMap, RebootStartsOverAndResynchronises) {
  BootTimeMapper m;
  for (int s = 1; s <= 5; ++s) {
    m.on_system_time(static_cast<uint64_t>((kBootUtc + s * kSec) / 1000), static_cast<uint32_t>(s * 1000),
                     kBootUtc + s * kSec + 20 * kMs);
  }
  m.on_timesync(kBootUtc + 6 * kSec, 6 * kSec + 1 * kMs, kBootUtc + 6 * kSec + 2 * kMs);
  ASSERT_EQ(m.source(), TimeSource::kTimesync);
  ASSERT_EQ(m.offset_ns(), kBootUtc);
  // The autopilot reboots at station UTC kBootUtc + 100 s: boot time restarts at zero.
  const int64_t reboot_utc = kBootUtc + 100 * kSec;
  const int64_t stamp = m.map(500 * kMs, reboot_utc + 500 * kMs + 30 * kMs);
  EXPECT_EQ(m.reboots(), 1u);
  EXPECT_EQ(m.source(), TimeSource::kArrival);  // old TIMESYNC/SYSTEM_TIME estimates are gone
  EXPECT_EQ(stamp, reboot_utc + 500 * kMs + 30 * kMs);
  m.on_system_time(static_cast<uint64_t>((reboot_utc + 1 * kSec) / 1000), 1000, reboot_utc + 1 * kSec + 10 * kMs);
  EXPECT_EQ(m.source(), TimeSource::kSystemTime);
  EXPECT_EQ(m.map(1200 * kMs, reboot_utc + 1200 * kMs + 80 * kMs), reboot_utc + 1200 * kMs);
  m.on_timesync(reboot_utc + 2 * kSec, 2 * kSec + 3 * kMs, reboot_utc + 2 * kSec + 6 * kMs);
  EXPECT_EQ(m.source(), TimeSource::kTimesync);
  EXPECT_EQ(m.offset_ns(), reboot_utc);
}

TEST(TimeMap, ReorderedFramesAreNotAReboot) {
  BootTimeMapper m;
  m.map(10 * kSec, kBootUtc + 10 * kSec + 5 * kMs);
  m.map(9800 * kMs, kBootUtc + 10 * kSec + 6 * kMs);  // 200 ms late datagram
  EXPECT_EQ(m.reboots(), 0u);
}

}  // namespace
}  // namespace uavloc::mav
