// The flight's event stream: deterministic for a seed, PANS limits and round robin, epoch rate,
// UART latency, MAVLink link loss, per-source switches, the truth/error split.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "flight_fixture.hpp"
#include "uavloc/sim/flight.hpp"

namespace uavloc::sim {
namespace {

using testing::paper_gds;

std::vector<FlightEvent> run(const SimSettings& s, uint64_t seed, FlightStats* stats = nullptr) {
  Flight f(s, MissionPath(s.path), paper_gds(), seed);
  std::vector<FlightEvent> out;
  while (auto e = f.next()) out.push_back(std::move(*e));
  if (stats) *stats = f.stats();
  return out;
}

bool same(const std::vector<FlightEvent>& a, const std::vector<FlightEvent>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].kind != b[i].kind || a[i].t_s != b[i].t_s || a[i].error != b[i].error ||
        a[i].ranges.size() != b[i].ranges.size()) {
      return false;
    }
    for (size_t k = 0; k < a[i].ranges.size(); ++k) {
      if (a[i].ranges[k].address != b[i].ranges[k].address || a[i].ranges[k].distance_m != b[i].ranges[k].distance_m) {
        return false;
      }
    }
  }
  return true;
}

TEST(Flight, DeterministicForASeedAndDifferentForAnother) {
  const SimSettings s;
  const auto a = run(s, 7), b = run(s, 7), c = run(s, 8);
  EXPECT_TRUE(same(a, b));
  EXPECT_FALSE(same(a, c));
}

TEST(Flight, EventsInTimeOrderFromHomeToHome) {
  const SimSettings s;
  FlightStats st;
  const auto ev = run(s, 1, &st);
  ASSERT_FALSE(ev.empty());
  for (size_t i = 1; i < ev.size(); ++i) EXPECT_LE(ev[i - 1].t_s, ev[i].t_s);
  EXPECT_EQ(ev.front().kind, FlightEvent::Kind::kPose);
  EXPECT_EQ(ev.front().truth, Eigen::Vector3d::Zero());
  const auto last_pose = std::find_if(ev.rbegin(), ev.rend(), [](const auto& e) { return e.kind == FlightEvent::Kind::kPose; });
  EXPECT_EQ(last_pose->truth, Eigen::Vector3d::Zero());
  // One pose per Iw / speed = 0.1 s over the whole flight.
  const double duration = PathTimeline(MissionPath(s.path), s.speed_mps, s.climb_rate_mps).duration_s();
  EXPECT_NEAR(static_cast<double>(st.poses), duration / 0.1, 2.0);
  EXPECT_EQ(st.ranges, std::accumulate(st.ranges_per_gd.begin(), st.ranges_per_gd.end(), uint64_t{0}));
  for (uint64_t n : st.ranges_per_gd) EXPECT_GT(n, 50u);  // every GD is ranged along the scans
}

TEST(Flight, PansAtMostMaxAnchorsRoundRobinAtTheEpochRate) {
  SimSettings s;
  s.pans.max_anchors = 3;
  s.pans.epoch_hz = 5;
  s.link.environment = Environment::kOpen;
  FlightStats st;
  const auto ev = run(s, 2, &st);
  std::map<uint16_t, int> seen;
  double prev_t = -1;
  int lines = 0;
  for (const auto& e : ev) {
    if (e.kind != FlightEvent::Kind::kUwbLine) continue;
    ++lines;
    EXPECT_LE(e.ranges.size(), 3u);
    EXPECT_GE(e.ranges.size(), 1u);
    // Epochs only at multiples of 1 / 5 s.
    EXPECT_NEAR(std::remainder(e.t_s, 0.2), 0, 1e-9);
    EXPECT_GT(e.t_s, prev_t);
    prev_t = e.t_s;
    for (const auto& r : e.ranges) ++seen[r.address];
  }
  EXPECT_EQ(static_cast<uint64_t>(lines), st.epochs);
  EXPECT_EQ(seen.size(), 10u);  // round robin reaches every GD
}

TEST(Flight, UartLatencyDelaysEveryLineAndKeepsTheData) {
  SimSettings s;
  const auto a = run(s, 3);
  s.pans.uart_latency_ms = 35;
  const auto b = run(s, 3);
  std::vector<const FlightEvent*> la, lb;
  for (const auto& e : a) if (e.kind == FlightEvent::Kind::kUwbLine) la.push_back(&e);
  for (const auto& e : b) if (e.kind == FlightEvent::Kind::kUwbLine) lb.push_back(&e);
  ASSERT_EQ(la.size(), lb.size());
  ASSERT_FALSE(la.empty());
  for (size_t i = 0; i < la.size(); ++i) {
    EXPECT_NEAR(lb[i]->t_s - la[i]->t_s, 0.035, 1e-9);
    ASSERT_EQ(la[i]->ranges.size(), lb[i]->ranges.size());
    EXPECT_EQ(la[i]->ranges[0].distance_m, lb[i]->ranges[0].distance_m);
  }
}

TEST(Flight, MavlinkLinkLossForTheConfiguredInterval) {
  SimSettings s;
  s.link_loss_start_s = 40;
  s.link_loss_duration_s = 12.5;
  FlightStats st;
  const auto ev = run(s, 4, &st);
  uint64_t lost = 0;
  for (const auto& e : ev) {
    if (e.kind != FlightEvent::Kind::kPose) continue;
    EXPECT_EQ(e.mavlink_lost, e.t_s >= 40 && e.t_s < 52.5) << e.t_s;
    lost += e.mavlink_lost;
  }
  EXPECT_EQ(lost, 125u);
  EXPECT_EQ(st.poses_lost, 125u);
}

TEST(Flight, ErrorSplitAndSwitches) {
  SimSettings s;
  s.errors.gps = false;
  for (const auto& e : run(s, 5)) {
    if (e.kind != FlightEvent::Kind::kPose) continue;
    EXPECT_EQ(e.error.x(), 0);
    EXPECT_EQ(e.error.y(), 0);
  }
  s.errors.mode = NoiseMode::kNone;
  sync_link(s);
  s.link.environment = Environment::kOpen;
  Flight f(s, MissionPath(s.path), paper_gds(), 5);
  const auto gds = paper_gds();
  // Without noise every range is the exact slant distance from the true position at epoch time.
  while (auto e = f.next()) {
    if (e->kind == FlightEvent::Kind::kPose) {
      EXPECT_EQ(e->error, Eigen::Vector3d::Zero());
      continue;
    }
    const Eigen::Vector3d p = f.true_position(e->t_s);
    for (const auto& r : e->ranges) {
      const auto& g = gds[static_cast<size_t>(r.address - 0x1A01)];
      EXPECT_NEAR(r.distance_m, (p - g.pos).norm(), 1e-9);
      EXPECT_LE(r.distance_m, 60);
    }
  }
}

}  // namespace
}  // namespace uavloc::sim
