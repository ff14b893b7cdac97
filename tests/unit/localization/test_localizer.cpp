// The localizer core driven by a FakeClock: announcement, provisional rate limit, finals after the
// grace period for every configured GD, late data after the final.
#include <gtest/gtest.h>

#include <map>
#include <stdexcept>

#include "scan_fixture.hpp"
#include "uavloc/localization/localizer.hpp"

namespace uavloc::localization {
namespace {

constexpr int64_t kT0 = 1'700'000'000'000'000'000;
constexpr int64_t kPosePeriodNs = 100'000'000;  // 10 Hz at 10 m/s: a pose every metre

struct Gd {
  std::string id;
  Eigen::Vector3d p;
};

// GD5 and GD6 of the paper, and one far outside the scanned area (never heard).
const std::vector<Gd> kGds{{"GD5", {15, 0, 1}}, {"GD6", {45, 0, 1.5}}, {"FAR", {500, 500, 1}}};

std::vector<GroundDeviceInfo> infos() {
  std::vector<GroundDeviceInfo> v;
  for (const auto& g : kGds) v.push_back({g.id, g.p.z()});
  return v;
}

class LocalizerTest : public ::testing::Test {
 protected:
  // Flies waypoints [from, to): pose i at kT0 + i * 100 ms, then the ranges of every GD within
  // 60 m stamped halfway to the next pose (so they wait for it and are interpolated), then polls.
  // The clock follows the stamps.
  void fly(size_t from, size_t to) {
    for (size_t i = from; i < to && i < waypoints.size(); ++i) {
      const int64_t t = kT0 + static_cast<int64_t>(i) * kPosePeriodNs;
      clock.set(t);
      loc.add_pose("drone1", Pose{t, waypoints[i], true});
      collect(loc.poll());
      if (i + 1 >= waypoints.size()) break;
      const Eigen::Vector3d mid = (waypoints[i] + waypoints[i + 1]) / 2;
      for (const auto& g : kGds) {
        if ((mid.head<2>() - g.p.head<2>()).norm() > 60) continue;
        loc.add_range(Range{"drone1", g.id, t + kPosePeriodNs / 2, (mid - g.p).norm(), 100});
      }
    }
  }
  void collect(std::vector<EstimateUpdate> us) {
    for (auto& u : us) updates[u.gd_id].push_back(std::move(u));
  }
  std::vector<EstimateUpdate> poll_at(int64_t t) {
    clock.set(t);
    auto us = loc.poll();
    collect(us);
    return us;
  }

  std::vector<Eigen::Vector3d> waypoints = testing::scan_waypoints();
  FakeClock clock{kT0};
  Localizer loc{infos(), LocalizerParams{}, clock};
  std::map<std::string, std::vector<EstimateUpdate>> updates;
};

TEST_F(LocalizerTest, AnnouncesEveryConfiguredGdAtTheFirstPoll) {
  const auto first = poll_at(kT0);
  ASSERT_EQ(first.size(), kGds.size());
  for (const auto& u : first) {
    EXPECT_EQ(u.status, Status::kInsufficient);
    EXPECT_EQ(u.algorithm, "lsq");
    ASSERT_TRUE(std::holds_alternative<NotLocalized>(u.result));
    EXPECT_EQ(std::get<NotLocalized>(u.result).reason, "no measurements");
  }
  EXPECT_TRUE(poll_at(kT0 + kPosePeriodNs).empty());  // nothing new, nothing published
}

TEST_F(LocalizerTest, ProvisionalEstimatesAreRateLimitedAndNeverFinalWhileFlying) {
  fly(0, waypoints.size());
  const auto& gd5 = updates["GD5"];
  ASSERT_GT(gd5.size(), 3u);
  bool saw_degenerate = false;
  for (size_t i = 0; i < gd5.size(); ++i) {
    EXPECT_TRUE(gd5[i].status == Status::kInsufficient || gd5[i].status == Status::kProvisional);
    if (i > 0) {
      EXPECT_GE(gd5[i].stamp_ns - gd5[i - 1].stamp_ns, 1'000'000'000);  // period 1 s
    }
    if (const auto* nl = std::get_if<NotLocalized>(&gd5[i].result))
      saw_degenerate |= nl->reason.rfind("degenerate geometry", 0) == 0;
  }
  // Heard first from the x = -20 scan only: not localizable until the next scan.
  EXPECT_TRUE(saw_degenerate);
  ASSERT_EQ(gd5.back().status, Status::kProvisional);
  EXPECT_LT((std::get<Estimate>(gd5.back().result).xy_m - kGds[0].p.head<2>()).norm(), 1e-6);
  // Only the announcement for a GD that is never heard.
  EXPECT_EQ(updates["FAR"].size(), 1u);
  EXPECT_FALSE(loc.finalized());
  EXPECT_EQ(loc.association().rejected_total(), 0u);
  EXPECT_EQ(loc.pending_ranges(), 0u);
}

TEST_F(LocalizerTest, FinalForEveryGdAfterTheGracePeriod) {
  fly(0, waypoints.size());
  updates.clear();
  const int64_t done = clock.now_ns() + 1'000'000'000;
  clock.set(done);
  loc.set_mission_done(true);
  // Grace: wait for late ranges (provisional updates of the last data may still come).
  for (const int64_t t : {done, done + 900'000'000})
    for (const auto& u : poll_at(t)) EXPECT_NE(u.status, Status::kFinal) << u.gd_id;
  EXPECT_FALSE(loc.finalized());
  const auto finals = poll_at(done + 1'000'000'000);     // final_grace_s = 1
  ASSERT_EQ(finals.size(), kGds.size());
  for (const auto& u : finals) {
    const Gd& g =
        *std::find_if(kGds.begin(), kGds.end(), [&](const Gd& x) { return x.id == u.gd_id; });
    EXPECT_DOUBLE_EQ(u.z_m, g.p.z());
    if (u.gd_id == "FAR") {
      EXPECT_EQ(u.status, Status::kFailed);
      EXPECT_EQ(std::get<NotLocalized>(u.result).reason, "no measurements");
    } else {
      ASSERT_EQ(u.status, Status::kFinal) << u.gd_id;
      const Estimate& e = std::get<Estimate>(u.result);
      EXPECT_LT((e.xy_m - g.p.head<2>()).norm(), 1e-6) << u.gd_id;
      EXPECT_EQ(e.measurements_used, loc.measurements(u.gd_id).size() -
                                         static_cast<size_t>(std::count_if(
                                             loc.measurements(u.gd_id).begin(),
                                             loc.measurements(u.gd_id).end(),
                                             [](const Measurement& m) { return m.ground_m < 5; })));
    }
  }
  EXPECT_TRUE(loc.finalized());
  EXPECT_TRUE(poll_at(done + 5'000'000'000).empty());  // nothing new: finals stand
}

TEST_F(LocalizerTest, RangesAfterTheFinalAreRecomputedAndRepublishedFinal) {
  // Fly the first third only: GD6 (x = 45) is heard from few scans.
  fly(0, waypoints.size() / 3);
  const int64_t done = clock.now_ns();
  loc.set_mission_done(true);
  const auto finals = poll_at(done + 1'000'000'000);
  ASSERT_EQ(finals.size(), kGds.size());
  updates.clear();
  // Late data (e.g. a replayed backlog) for the rest of the flight.
  fly(waypoints.size() / 3, waypoints.size());
  poll_at(clock.now_ns() + 2'000'000'000);
  ASSERT_FALSE(updates["GD6"].empty());
  for (const auto& u : updates["GD6"])
    EXPECT_TRUE(u.status == Status::kFinal || u.status == Status::kFailed);
  ASSERT_EQ(updates["GD6"].back().status, Status::kFinal);
  const Estimate& e = std::get<Estimate>(updates["GD6"].back().result);
  EXPECT_LT((e.xy_m - kGds[1].p.head<2>()).norm(), 1e-6);
  EXPECT_TRUE(updates["FAR"].empty());  // no new data, no republication
}

TEST_F(LocalizerTest, RecomputesOnDemand) {
  fly(0, waypoints.size() / 2);
  const Result r = loc.estimate("GD5", "lsq");
  ASSERT_TRUE(localized(r));
  EXPECT_LT((std::get<Estimate>(r).xy_m - kGds[0].p.head<2>()).norm(), 1e-6);
  EXPECT_EQ(std::get<NotLocalized>(loc.estimate("FAR", "lsq")).reason, "no measurements");
  EXPECT_THROW(loc.estimate("GD99", "lsq"), std::invalid_argument);
  EXPECT_THROW(loc.estimate("GD5", "nope"), std::invalid_argument);
}

TEST_F(LocalizerTest, ANewFlightReturnsToProvisional) {
  fly(0, waypoints.size());
  loc.set_mission_done(true);
  poll_at(clock.now_ns() + 2'000'000'000);
  updates.clear();
  loc.set_mission_done(false);
  poll_at(clock.now_ns() + 100'000'000);
  ASSERT_FALSE(updates["GD5"].empty());
  EXPECT_EQ(updates["GD5"].back().status, Status::kProvisional);
  EXPECT_EQ(updates["FAR"].back().status, Status::kInsufficient);
}

TEST(Localizer, RejectsBadSetups) {
  FakeClock clock;
  LocalizerParams p;
  EXPECT_THROW(Localizer({}, p, clock), std::invalid_argument);
  EXPECT_THROW(Localizer({{"GD1", 1}, {"GD1", 1}}, p, clock), std::invalid_argument);
  p.algorithms = {"nope"};
  EXPECT_THROW(Localizer({{"GD1", 1}}, p, clock), std::invalid_argument);
  p.algorithms = {};
  EXPECT_THROW(Localizer({{"GD1", 1}}, p, clock), std::invalid_argument);
  p.algorithms = {"lsq", "lsq"};  // named twice: published once
  Localizer once({{"GD1", 1}}, p, clock);
  EXPECT_EQ(once.poll().size(), 1u);
}

TEST(Status, Names) {
  EXPECT_EQ(to_string(Status::kInsufficient), "INSUFFICIENT");
  EXPECT_EQ(to_string(Status::kProvisional), "PROVISIONAL");
  EXPECT_EQ(to_string(Status::kFinal), "FINAL");
  EXPECT_EQ(to_string(Status::kFailed), "FAILED");
}

}  // namespace
}  // namespace uavloc::localization
