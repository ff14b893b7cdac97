// EpochClock with synthetic brackets: exact periodic epochs seen through random one-sided delays
// (streamed lines) and through polling (TLV), a tag clock 100 ppm off, missing epochs, phase jumps
// later and earlier, a long silence, and non-periodic input that must not lock.
#include "uavloc/uwb/epoch_clock.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "uavloc/uwb/session.hpp"

#include <cmath>
#include <cstdint>
#include <random>

namespace uavloc::uwb {
namespace {

constexpr int64_t kMs = 1'000'000;
constexpr int64_t kT0 = 1'700'000'000'000'000'000;

EpochClockOptions opts(double hz) {
  EpochClockOptions o;
  o.epoch_hz = hz;
  return o;
}

// A delay of the streamed line: mostly under a millisecond, a tail of several (scheduling).
int64_t line_delay(std::mt19937_64& rng) {
  std::exponential_distribution<double> d(1.0 / 0.6);  // mean 0.6 ms
  std::bernoulli_distribution late(0.05);
  double ms = d(rng);
  if (late(rng)) ms += std::uniform_real_distribution<double>(2, 15)(rng);
  return static_cast<int64_t>(ms * 1e6);
}

struct StreamRun {
  int locked = 0;
  int checked = 0;
  int64_t max_err_ns = 0;  // over locked stamps after `settle`
  int first_locked = -1;
};

// Streamed lines: epoch k at truth(k), arriving after a one-sided delay; the bracket is
// [arrival - T/2, arrival], the fallback the arrival.
template <typename Truth, typename Keep>
StreamRun stream(EpochClock& c, int n, int settle, Truth truth, Keep keep, uint64_t seed = 1) {
  std::mt19937_64 rng(seed);
  StreamRun r;
  const auto half = static_cast<int64_t>(c.nominal_period_ns() / 2);
  for (int k = 0; k < n; ++k) {
    const int64_t e = truth(k);
    const int64_t arrival = e + line_delay(rng);
    if (!keep(k)) continue;
    const EpochStamp s = c.update(arrival - half, arrival, arrival);
    if (!s.locked) {
      EXPECT_EQ(s.stamp_ns, arrival) << "unlocked stamps are the fallback";
      continue;
    }
    ++r.locked;
    if (r.first_locked < 0) r.first_locked = k;
    if (k >= settle) {
      ++r.checked;
      r.max_err_ns = std::max(r.max_err_ns, std::abs(s.stamp_ns - e));
    }
  }
  return r;
}

TEST(EpochClock, LocksOntoPeriodicEpochsThroughOneSidedDelays) {
  EpochClock c(opts(10));
  const StreamRun r = stream(c, 3000, 40, [](int k) { return kT0 + 37 * kMs + k * 100 * kMs; }, [](int) { return true; });
  EXPECT_TRUE(c.locked());
  EXPECT_LE(r.first_locked, 40);
  EXPECT_GT(r.checked, 2900);
  EXPECT_LT(r.max_err_ns, 1 * kMs);
  EXPECT_EQ(c.stats().locks, 1u);
  EXPECT_EQ(c.stats().relocks, 0u);
  EXPECT_NEAR(c.period_ns(), 100e6, 100e6 * 2e-6);
  // Mean |correction| is the mean delay that was taken out (~1.2 ms here), not zero.
  EXPECT_GT(c.stats().abs_correction_us / c.stats().locked_epochs, 300u);
}

TEST(EpochClock, TracksATagClock100PpmOff) {
  for (const double ppm : {100.0, -100.0}) {
    EpochClock c(opts(40));  // the simulator at x4
    const double period = 25e6 * (1 + ppm * 1e-6);
    const StreamRun r = stream(c, 20000, 300, [&](int k) { return kT0 + static_cast<int64_t>(k * period); },
                         [](int) { return true; });
    EXPECT_TRUE(c.locked()) << ppm;
    EXPECT_GT(r.checked, 19000) << ppm;
    EXPECT_LT(r.max_err_ns, 1 * kMs) << ppm;
    EXPECT_NEAR(c.period_ns(), period, 25e6 * 10e-6) << ppm;
    EXPECT_EQ(c.stats().relocks, 0u) << ppm << " inconsistent " << c.stats().inconsistent << " locks " << c.stats().locks << " locked " << r.locked;
  }
}

TEST(EpochClock, InfersMissingEpochsFromTheGap) {
  EpochClock c(opts(10));
  std::mt19937_64 drop(7);
  const StreamRun r = stream(
      c, 4000, 40, [](int k) { return kT0 + k * 100 * kMs; },
      [&](int k) {
        if (k >= 1000 && k < 1030) return false;  // 3 s without data
        if (k >= 2000 && k < 2002) return false;
        return k < 40 || std::uniform_real_distribution<double>(0, 1)(drop) > 0.2;
      });
  EXPECT_TRUE(c.locked());
  EXPECT_GT(r.checked, 2800);
  EXPECT_LT(r.max_err_ns, 1 * kMs);
  EXPECT_EQ(c.stats().relocks, 0u);
}

// Epochs move by `jump` at epoch 1000 (a reset of the tag): the clock re-acquires, and every
// locked stamp from 150 epochs after the jump on is right again.
void expect_reacquires(double jump_periods) {
  EpochClock c(opts(10));
  std::mt19937_64 rng(3);
  const auto half = static_cast<int64_t>(c.nominal_period_ns() / 2);
  int64_t max_err = 0;
  int locked_after = 0;
  for (int k = 0; k < 3000; ++k) {
    const int64_t e = kT0 + k * 100 * kMs + (k >= 1000 ? static_cast<int64_t>(jump_periods * 100 * kMs) : 0);
    const int64_t arrival = e + line_delay(rng);
    const EpochStamp s = c.update(arrival - half, arrival, arrival);
    if (s.locked && (k < 1000 - 1 || k >= 1150)) {
      max_err = std::max(max_err, std::abs(s.stamp_ns - e));
      locked_after += k >= 1150;
    }
  }
  EXPECT_TRUE(c.locked()) << jump_periods;
  EXPECT_GE(c.stats().relocks, 1u) << jump_periods;
  EXPECT_GT(locked_after, 1800) << jump_periods;
  EXPECT_LT(max_err, 1 * kMs) << jump_periods;
}

TEST(EpochClock, ReacquiresAfterAPhaseJumpLaterWithinTheBracket) { expect_reacquires(0.37); }
TEST(EpochClock, ReacquiresAfterAPhaseJumpLaterOutsideTheBracket) { expect_reacquires(0.62); }
TEST(EpochClock, ReacquiresAfterAPhaseJumpEarlier) { expect_reacquires(-0.3); }

TEST(EpochClock, ReacquiresAfterALongSilence) {
  EpochClock c(opts(10));
  stream(c, 500, 0, [](int k) { return kT0 + k * 100 * kMs; }, [](int) { return true; });
  ASSERT_TRUE(c.locked());
  const int64_t later = kT0 + 500 * 100 * kMs + 60'000 * kMs + 13 * kMs;
  EXPECT_FALSE(c.update(later - 50 * kMs, later, later).locked);
  EXPECT_EQ(c.stats().relocks, 1u);
}

TEST(EpochClock, PolledBracketsLockOntoTheArrivalEnvelope) {
  // TLV: polls every 47 ms (not locked to the 100 ms epochs), each answered 4 ms later; the answer
  // holds the latest epoch. New data in an answer: the epoch happened after the previous request.
  EpochClock c(opts(10));
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int64_t> jitter(0, 2 * kMs);
  int64_t prev_sent = 0;
  int last_epoch = -1;
  int64_t max_err = 0;
  int checked = 0;
  for (int64_t sent = kT0; sent < kT0 + 600'000 * kMs; sent += 47 * kMs + jitter(rng)) {
    const int epoch = static_cast<int>((sent - kT0 - 21 * kMs) / (100 * kMs));  // latest epoch
    if (sent - kT0 >= 21 * kMs && epoch != last_epoch && prev_sent != 0) {
      const int64_t e = kT0 + 21 * kMs + epoch * 100 * kMs;
      const int64_t arrival = sent + 4 * kMs;
      const EpochStamp s = c.update(prev_sent, arrival, prev_sent + (sent - prev_sent) / 2);
      if (s.locked && epoch > 300) {
        ++checked;
        max_err = std::max(max_err, std::abs(s.stamp_ns - (e + 4 * kMs)));  // envelope: + 4 ms
      }
    }
    if (sent - kT0 >= 21 * kMs) last_epoch = epoch;
    prev_sent = sent;
  }
  EXPECT_TRUE(c.locked());
  EXPECT_GT(checked, 5000);
  EXPECT_LT(max_err, 1 * kMs);
}

TEST(EpochClock, NonPeriodicInputDoesNotLock) {
  EpochClock c(opts(10));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> gap(0.3, 1.7);
  int64_t t = kT0;
  int locked = 0;
  for (int k = 0; k < 5000; ++k) {
    t += static_cast<int64_t>(gap(rng) * 100 * kMs);
    const EpochStamp s = c.update(t - 50 * kMs, t, t);
    locked += s.locked;
    if (!s.locked) {
      EXPECT_EQ(s.stamp_ns, t);
    }
  }
  EXPECT_EQ(locked, 0);
  EXPECT_EQ(c.stats().locks, 0u);
  EXPECT_GT(c.stats().inconsistent, 1000u);
}

TEST(EpochClock, AnEpochFasterThanNominalDoesNotLock) {
  // 12 Hz epochs against a 10 Hz configuration: beyond the tracked rate error.
  EpochClock c(opts(10));
  const StreamRun r = stream(c, 2000, 0, [](int k) { return kT0 + int64_t{k} * 83'333'333; }, [](int) { return true; });
  EXPECT_EQ(r.locked, 0);
}

TEST(EpochClock, ResetForgetsTheGrid) {
  EpochClock c(opts(10));
  stream(c, 100, 0, [](int k) { return kT0 + k * 100 * kMs; }, [](int) { return true; });
  ASSERT_TRUE(c.locked());
  c.reset();
  EXPECT_FALSE(c.locked());
  EXPECT_EQ(c.stats().relocks, 1u);
  const int64_t t = kT0 + 100 * 100 * kMs;
  EXPECT_FALSE(c.update(t - 50 * kMs, t, t).locked);
}

// The clock wired into a line session: stamps handed to the sink come from the grid once locked,
// and the counters say so; with the clock off they are the arrivals.
TEST(EpochClock, LinesSessionStampsFromTheGridOnceLocked) {
  for (const bool on : {true, false}) {
    SessionOptions o;
    o.format = Format::kLines;
    o.epoch_clock = on;
    o.clock.epoch_hz = 10;
    StreamStats stats;
    std::vector<int64_t> stamps;
    LinesSession session(o, stats, [&](const Epoch&, int64_t t) { stamps.push_back(t); });
    std::mt19937_64 rng(2);
    std::vector<int64_t> truth, arrivals;
    for (int k = 0; k < 200; ++k) {
      truth.push_back(kT0 + k * 100 * kMs);
      arrivals.push_back(truth.back() + line_delay(rng));
      session.on_bytes("1A01,12.5\n", arrivals.back());
    }
    ASSERT_EQ(stamps.size(), 200u);
    int64_t max_err = 0;
    for (size_t k = 40; k < stamps.size(); ++k) {
      max_err = std::max(max_err, std::abs(stamps[k] - (on ? truth[k] : arrivals[k])));
    }
    EXPECT_LT(max_err, on ? 1 * kMs : 1) << on;
    EXPECT_EQ(stats.clock_locked.load(), on ? 1u : 0u);
    EXPECT_EQ(stats.clock_locks.load(), on ? 1u : 0u);
    EXPECT_EQ(stats.clock_stamps.load(), on ? 200u - 15u : 0u);
  }
}

}  // namespace
}  // namespace uavloc::uwb
