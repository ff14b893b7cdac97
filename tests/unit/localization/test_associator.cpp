// Association: interpolation, never extrapolating, and every rejection reason with its counter.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "uavloc/localization/associator.hpp"

namespace uavloc::localization {
namespace {

constexpr int64_t kT0 = 1'700'000'000'000'000'000;  // an arbitrary UTC instant
int64_t at(double s) { return kT0 + static_cast<int64_t>(std::llround(s * 1e9)); }

Pose pose(double t_s, Eigen::Vector3d p, bool usable = true) { return Pose{at(t_s), p, usable}; }
Range range(double t_s, double slant_m = 30, std::string gd = "GD1", std::string drone = "drone1") {
  return Range{std::move(drone), std::move(gd), at(t_s), slant_m, 100};
}

class AssociatorTest : public ::testing::Test {
 protected:
  Associator make(AssociatorParams p = {}) {
    return Associator(p, {{"GD1", 1.0}, {"GD2", 2.0}}, clock);
  }
  FakeClock clock{kT0};
};

TEST_F(AssociatorTest, InterpolatesLinearlyAtTheMidpoint) {
  auto a = make();
  a.add_pose("drone1", pose(0.0, {0, 0, 20}));
  a.add_pose("drone1", pose(0.2, {10, 20, 22}));
  const RangeOutcome o = a.add_range(range(0.1, 30));
  ASSERT_TRUE(o.measurement);
  EXPECT_NEAR((o.measurement->waypoint_m - Eigen::Vector3d(5, 10, 21)).norm(), 0, 1e-9);
  EXPECT_EQ(o.measurement->stamp_ns, at(0.1));
  EXPECT_EQ(o.measurement->gd_id, "GD1");
  EXPECT_EQ(o.measurement->drone_id, "drone1");
  EXPECT_DOUBLE_EQ(o.measurement->slant_m, 30);
  // GD1 at 1 m: dz = 20, ground = sqrt(30^2 - 20^2).
  EXPECT_NEAR(o.measurement->ground_m, std::sqrt(500.0), 1e-9);
  EXPECT_EQ(a.stats().measurements, 1u);
}

TEST_F(AssociatorTest, UsesThePoseItselfAtAPoseStamp) {
  auto a = make();
  a.add_pose("drone1", pose(0.0, {0, 0, 20}));
  a.add_pose("drone1", pose(0.1, {1.25, -3.5, 20.75}));
  a.add_pose("drone1", pose(0.2, {9, 9, 9}));
  const RangeOutcome o = a.add_range(range(0.1));
  ASSERT_TRUE(o.measurement);
  EXPECT_EQ(o.measurement->waypoint_m, Eigen::Vector3d(1.25, -3.5, 20.75));
  // At the newest pose's stamp: associated at once, not pending.
  const RangeOutcome newest = a.add_range(range(0.2));
  ASSERT_TRUE(newest.measurement);
  EXPECT_EQ(newest.measurement->waypoint_m, Eigen::Vector3d(9, 9, 9));
}

TEST_F(AssociatorTest, SubtractsTheConfiguredLatency) {
  AssociatorParams p;
  p.latency_s = 0.05;
  auto a = make(p);
  a.add_pose("drone1", pose(0.0, {0, 0, 20}));
  a.add_pose("drone1", pose(0.1, {10, 0, 20}));
  const RangeOutcome o = a.add_range(range(0.1));  // looked up at 0.05
  ASSERT_TRUE(o.measurement);
  EXPECT_NEAR(o.measurement->waypoint_m.x(), 5, 1e-9);
  EXPECT_EQ(o.measurement->stamp_ns, at(0.1));  // the measurement keeps the range's own stamp
}

TEST_F(AssociatorTest, NeverExtrapolatesARangeWaitsForTheNextPose) {
  auto a = make();
  a.add_pose("drone1", pose(0.0, {0, 0, 20}));
  a.add_pose("drone1", pose(0.1, {1, 0, 20}));
  const RangeOutcome o = a.add_range(range(0.15));
  EXPECT_TRUE(o.pending());
  EXPECT_EQ(a.pending(), 1u);
  EXPECT_EQ(a.stats().measurements, 0u);
  // A pose of another drone does not resolve it.
  EXPECT_TRUE(a.add_pose("drone2", pose(0.3, {0, 0, 20})).empty());
  EXPECT_EQ(a.pending(), 1u);
  // The drone's next pose does: interpolated between 0.1 and 0.2, where it really was.
  const auto ms = a.add_pose("drone1", pose(0.2, {3, 0, 20}));
  ASSERT_EQ(ms.size(), 1u);
  EXPECT_NEAR(ms[0].waypoint_m.x(), 2, 1e-9);
  EXPECT_EQ(ms[0].stamp_ns, at(0.15));
  EXPECT_EQ(a.pending(), 0u);
  EXPECT_EQ(a.stats().measurements, 1u);
}

TEST_F(AssociatorTest, RangesBeforeAnyPoseWaitAndResolveInOrder) {
  // A late-joining localizer may get the RangeSample backlog before the DronePose backlog.
  auto a = make();
  for (int i = 1; i <= 4; ++i) EXPECT_TRUE(a.add_range(range(0.1 * i - 0.05)).pending());
  EXPECT_TRUE(a.add_pose("drone1", pose(0.0, {0, 0, 20})).empty());
  std::vector<double> xs;
  for (int i = 1; i <= 4; ++i)
    for (const auto& m : a.add_pose("drone1", pose(0.1 * i, {1.0 * i, 0, 20})))
      xs.push_back(m.waypoint_m.x());
  ASSERT_EQ(xs.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(xs[static_cast<size_t>(i)], i + 0.5, 1e-9);
}

TEST_F(AssociatorTest, RejectsWhenTheBracketingPosesAreTooFarApart) {
  AssociatorParams p;
  p.max_pose_gap_s = 0.5;
  auto a = make(p);
  a.add_pose("drone1", pose(0.0, {0, 0, 20}));
  a.add_pose("drone1", pose(0.4, {4, 0, 20}));
  a.add_pose("drone1", pose(1.0, {10, 0, 20}));  // 0.6 s after the previous one
  EXPECT_TRUE(a.add_range(range(0.3)).measurement);
  const RangeOutcome o = a.add_range(range(0.7));
  ASSERT_TRUE(o.rejected);
  EXPECT_EQ(*o.rejected, RejectReason::kPoseGap);
  EXPECT_EQ(a.stats().rejected_by(RejectReason::kPoseGap), 1u);
  // A pending range resolved across a gap is rejected too.
  EXPECT_TRUE(a.add_range(range(1.5)).pending());
  EXPECT_TRUE(a.add_pose("drone1", pose(2.0, {20, 0, 20})).empty());
  EXPECT_EQ(a.stats().rejected_by(RejectReason::kPoseGap), 2u);
  EXPECT_EQ(a.pending(), 0u);
}

TEST_F(AssociatorTest, RejectsWhenABracketingPoseIsUnusable) {
  auto a = make();
  a.add_pose("drone1", pose(0.0, {0, 0, 20}));
  a.add_pose("drone1", pose(0.1, {1, 0, 20}, false));
  a.add_pose("drone1", pose(0.2, {2, 0, 20}));
  a.add_pose("drone1", pose(0.3, {3, 0, 20}));
  for (double t : {0.05, 0.1, 0.15}) {
    const RangeOutcome o = a.add_range(range(t));
    ASSERT_TRUE(o.rejected) << t;
    EXPECT_EQ(*o.rejected, RejectReason::kUnusablePose) << t;
  }
  EXPECT_TRUE(a.add_range(range(0.2)).measurement);   // exactly at a usable pose
  EXPECT_TRUE(a.add_range(range(0.25)).measurement);  // both neighbours usable
  EXPECT_EQ(a.stats().rejected_by(RejectReason::kUnusablePose), 3u);
  EXPECT_EQ(a.stats().measurements, 2u);
}

TEST_F(AssociatorTest, RejectsRangesOlderThanTheBuffer) {
  AssociatorParams p;
  p.pose_buffer_s = 10;
  auto a = make(p);
  for (int i = 0; i <= 200; ++i) a.add_pose("drone1", pose(0.1 * i, {0.1 * i, 0, 20}));  // 0..20 s
  const RangeOutcome old = a.add_range(range(5.0));
  ASSERT_TRUE(old.rejected);
  EXPECT_EQ(*old.rejected, RejectReason::kTooOld);
  const RangeOutcome recent = a.add_range(range(10.05));  // inside the last 10 s
  ASSERT_TRUE(recent.measurement);
  EXPECT_NEAR(recent.measurement->waypoint_m.x(), 10.05, 1e-9);
  EXPECT_EQ(a.stats().rejected_by(RejectReason::kTooOld), 1u);
}

TEST_F(AssociatorTest, RejectsRangesBeforeTheFirstPose) {
  auto a = make();
  a.add_pose("drone1", pose(1.0, {0, 0, 20}));
  const RangeOutcome o = a.add_range(range(0.5));
  ASSERT_TRUE(o.rejected);
  EXPECT_EQ(*o.rejected, RejectReason::kTooOld);
}

TEST_F(AssociatorTest, OutOfOrderPosesAreInsertedSorted) {
  auto a = make();
  a.add_pose("drone1", pose(0.0, {0, 0, 20}));
  a.add_pose("drone1", pose(0.2, {2, 0, 20}));
  a.add_pose("drone1", pose(0.1, {1, 5, 20}));  // late
  const RangeOutcome o = a.add_range(range(0.15));
  ASSERT_TRUE(o.measurement);
  EXPECT_NEAR((o.measurement->waypoint_m - Eigen::Vector3d(1.5, 2.5, 20)).norm(), 0, 1e-9);
  // A repeated stamp replaces the earlier copy.
  a.add_pose("drone1", pose(0.1, {1, 0, 20}));
  const RangeOutcome o2 = a.add_range(range(0.1));
  ASSERT_TRUE(o2.measurement);
  EXPECT_EQ(o2.measurement->waypoint_m, Eigen::Vector3d(1, 0, 20));
  EXPECT_EQ(a.stats().poses, 4u);
}

TEST_F(AssociatorTest, PendingRangesWithoutAPoseExpireOnTheInjectedClock) {
  AssociatorParams p;
  p.pending_timeout_s = 5;
  auto a = make(p);
  EXPECT_TRUE(a.add_range(range(0.0, 30, "GD1", "ghost")).pending());
  clock.advance(std::chrono::seconds(4));
  EXPECT_EQ(a.expire(), 0u);
  EXPECT_EQ(a.pending(), 1u);
  clock.advance(std::chrono::seconds(2));
  EXPECT_EQ(a.expire(), 1u);
  EXPECT_EQ(a.pending(), 0u);
  EXPECT_EQ(a.stats().rejected_by(RejectReason::kNoPose), 1u);
}

TEST_F(AssociatorTest, BoundsThePendingQueue) {
  AssociatorParams p;
  p.max_pending = 3;
  auto a = make(p);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(a.add_range(range(1.0 + i)).pending());
  EXPECT_TRUE(a.add_range(range(5.0)).pending());  // evicts the oldest (1.0)
  EXPECT_EQ(a.pending(), 3u);
  EXPECT_EQ(a.stats().rejected_by(RejectReason::kNoPose), 1u);
  const RangeOutcome o = a.add_range(range(0.5));  // older than everything pending: evicted itself
  ASSERT_TRUE(o.rejected);
  EXPECT_EQ(*o.rejected, RejectReason::kNoPose);
}

TEST_F(AssociatorTest, RejectsBadSlantsAndUnknownGds) {
  auto a = make();
  a.add_pose("drone1", pose(0.0, {0, 0, 20}));
  a.add_pose("drone1", pose(1.0, {0, 0, 20}));
  for (double s : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(),
                   std::numeric_limits<double>::infinity()}) {
    const RangeOutcome o = a.add_range(range(0.1, s));
    ASSERT_TRUE(o.rejected) << s;
    EXPECT_EQ(*o.rejected, RejectReason::kBadSlant) << s;
  }
  const RangeOutcome o = a.add_range(range(0.1, 30, "GD99"));
  ASSERT_TRUE(o.rejected);
  EXPECT_EQ(*o.rejected, RejectReason::kUnknownGd);
  EXPECT_EQ(a.stats().rejected_by(RejectReason::kBadSlant), 4u);
  EXPECT_EQ(a.stats().rejected_by(RejectReason::kUnknownGd), 1u);
  EXPECT_EQ(a.stats().rejected_total(), 5u);
  EXPECT_EQ(a.stats().ranges, 5u);
}

TEST_F(AssociatorTest, GroundDistanceUsesTheGdHeight) {
  auto a = make();
  a.add_pose("drone1", pose(0.0, {0, 0, 22}));
  const RangeOutcome o = a.add_range(range(0.0, 25, "GD2"));  // GD2 at 2 m: dz = 20
  ASSERT_TRUE(o.measurement);
  EXPECT_NEAR(o.measurement->ground_m, 15, 1e-9);
  // A slant shorter than the height difference (noise) gives ground 0, not NaN.
  const RangeOutcome short_range = a.add_range(range(0.0, 19, "GD2"));
  ASSERT_TRUE(short_range.measurement);
  EXPECT_EQ(short_range.measurement->ground_m, 0);
}

TEST(RejectReason, NamesAreCounterSuffixes) {
  EXPECT_EQ(to_string(RejectReason::kBadSlant), "bad_slant");
  EXPECT_EQ(to_string(RejectReason::kUnknownGd), "unknown_gd");
  EXPECT_EQ(to_string(RejectReason::kTooOld), "too_old");
  EXPECT_EQ(to_string(RejectReason::kPoseGap), "pose_gap");
  EXPECT_EQ(to_string(RejectReason::kUnusablePose), "unusable_pose");
  EXPECT_EQ(to_string(RejectReason::kNoPose), "no_pose");
}

}  // namespace
}  // namespace uavloc::localization

// Issue 15: implausible input refused at the door, counted by reason, never a waypoint.
namespace uavloc::localization {
namespace {

AssociatorParams plausible() {
  AssociatorParams p;
  p.max_slant_m = 100;
  p.max_future_s = 10;
  p.max_speed_mps = 30;
  p.pose_noise_m = 1;
  p.area_x_min_m = -200;
  p.area_x_max_m = 200;
  p.area_y_min_m = -200;
  p.area_y_max_m = 200;
  return p;
}

TEST_F(AssociatorTest, RefusesRangesBeyondTheRadioAndFromTheFuture) {
  auto a = make(plausible());
  a.add_pose("drone1", pose(0.0, {0, 0, 20}));
  a.add_pose("drone1", pose(0.2, {1, 0, 20}));
  EXPECT_EQ(a.add_range(range(0.1, 1e9)).rejected, RejectReason::kImplausibleSlant);
  EXPECT_EQ(a.add_range(range(3600.0 * 24 * 365 * 70)).rejected, RejectReason::kFromFuture);
  EXPECT_TRUE(a.add_range(range(0.1, 99)).measurement);
  EXPECT_EQ(a.stats().rejected_by(RejectReason::kImplausibleSlant), 1u);
  EXPECT_EQ(a.stats().rejected_by(RejectReason::kFromFuture), 1u);
}

TEST_F(AssociatorTest, APoseFromTheFutureDoesNotPruneTheRealOnes) {
  auto a = make(plausible());
  for (int i = 0; i <= 10; ++i) a.add_pose("drone1", pose(0.1 * i, {0.5 * i, 0, 20}));
  a.add_pose("drone1", pose(3600.0 * 24 * 365 * 76, {0, 0, 20}));  // stamped in 2100
  EXPECT_EQ(a.stats().poses_rejected[static_cast<size_t>(PoseReject::kFromFuture)], 1u);
  // Association goes on as before.
  const RangeOutcome o = a.add_range(range(0.55));
  ASSERT_TRUE(o.measurement);
  EXPECT_NEAR(o.measurement->waypoint_m.x(), 2.75, 1e-9);
}

TEST_F(AssociatorTest, AJumpIsRefusedNotAWaypointAndAPoseOutsideTheAreaToo) {
  auto a = make(plausible());
  a.add_pose("drone1", pose(0.0, {0, 0, 20}));
  a.add_pose("drone1", pose(0.1, {1, 0, 20}));
  a.add_pose("drone1", pose(0.2, {151, 0, 20}));  // +150 m in 0.1 s
  a.add_pose("drone1", pose(0.3, {3, 0, 20}));
  a.add_pose("drone1", pose(0.4, {1e9, 1e9, 20}));  // far outside
  a.add_pose("drone1", pose(0.5, {5, 0, 20}));
  EXPECT_EQ(a.stats().poses_rejected[static_cast<size_t>(PoseReject::kJump)], 1u);
  EXPECT_EQ(a.stats().poses_rejected[static_cast<size_t>(PoseReject::kOutOfArea)], 1u);
  // The range at 0.2 is interpolated between the good poses at 0.1 and 0.3.
  const RangeOutcome o = a.add_range(range(0.2));
  ASSERT_TRUE(o.measurement);
  EXPECT_NEAR(o.measurement->waypoint_m.x(), 2, 1e-9);
  // Fast but possible (25 m/s) is not a jump.
  a.add_pose("drone1", pose(0.6, {7.5, 0, 20}));
  EXPECT_EQ(a.stats().poses_rejected[static_cast<size_t>(PoseReject::kJump)], 1u);
}

TEST_F(AssociatorTest, ThreeConsistentJumpsAreWhereTheDroneIs) {
  auto a = make(plausible());
  a.add_pose("drone1", pose(0.0, {0, 0, 20}));
  a.add_pose("drone1", pose(0.1, {0, 0, 20}));
  // A GPS re-fix 50 m away, then the drone flies on from there.
  for (int i = 0; i < 5; ++i) a.add_pose("drone1", pose(0.2 + 0.1 * i, {50 + 0.5 * i, 0, 20}));
  EXPECT_EQ(a.stats().poses_rejected[static_cast<size_t>(PoseReject::kJump)], 3u);
  // No range across the jump; after it, the new positions.
  EXPECT_EQ(a.add_range(range(0.15)).rejected, RejectReason::kUnusablePose);
  const RangeOutcome o = a.add_range(range(0.55));
  ASSERT_TRUE(o.measurement);
  EXPECT_NEAR(o.measurement->waypoint_m.x(), 51.75, 1e-9);
}

}  // namespace
}  // namespace uavloc::localization
