// Progress along the planned path: the tracker follows the flight order through the path's
// self-crossings, and the time left uses the observed rate.
#include <gtest/gtest.h>

#include <cmath>

#include "uavloc/dashboard/model.hpp"
#include "uavloc/dashboard/progress.hpp"

namespace uavloc::dashboard {
namespace {

MissionView paper_mission() {
  MissionView m;
  m.known = true;
  m.area_x_min_m = -20;
  m.area_x_max_m = 80;
  m.area_y_min_m = -50;
  m.area_y_max_m = 50;
  m.scan_spacing_m = 10;
  m.altitude_m = 20;
  m.gd_height_m = 1;
  m.speed_mps = 10;
  return m;
}

TEST(MissionPath, NeedsAnArea) {
  MissionView m = paper_mission();
  EXPECT_TRUE(mission_path(m).has_value());
  m.scan_spacing_m = kNaN;
  EXPECT_FALSE(mission_path(m).has_value());
  m = paper_mission();
  m.area_x_max_m = m.area_x_min_m;
  EXPECT_FALSE(mission_path(m).has_value());
}

// Positions exactly on the path every 2 m (the return leg to HOME crosses every scan; takeoff and
// landing are at the same x, y): the tracker gives back the distance flown each time.
TEST(PathProgress, FollowsTheWholePathInOrder) {
  const auto path = mission_path(paper_mission());
  ASSERT_TRUE(path);
  PathProgress p(*path);
  int64_t t = 1'000'000'000;
  for (double s = 0; s <= path->length_m(); s += 2.0) {
    const Eigen::Vector3d q = path->at(s);
    ASSERT_NEAR(p.update(q.x(), q.y(), q.z(), t), s, 1e-6) << "at s = " << s;
    t += 200'000'000;  // 10 m/s
  }
  EXPECT_NEAR(p.update(0, 0, 0, t), path->length_m(), 1e-6);  // landed: 100 %
  EXPECT_NEAR(p.remaining_s(10), 0.0, 1e-9);
}

TEST(PathProgress, ToleratesPositionErrorAndJoinsLate) {
  const auto path = mission_path(paper_mission());
  ASSERT_TRUE(path);
  PathProgress p(*path);
  // Joining in the middle of the third scan (x = 0), 1.5 m off to the east.
  const double s0 = 21 + std::hypot(20, 50) + 2 * 100 + 2 * 10 + 40;
  const Eigen::Vector3d q0 = path->at(s0);
  ASSERT_NEAR(q0.x(), 0, 1e-9);
  EXPECT_NEAR(p.update(q0.x() + 1.5, q0.y(), q0.z(), 1), s0, 1e-6);
  const Eigen::Vector3d q1 = path->at(s0 + 10);
  EXPECT_NEAR(p.update(q1.x() - 1.0, q1.y(), q1.z(), 2), s0 + 10, 1e-6);
  // A GPS glitch back towards a scan flown long ago does not move progress back by more than the
  // window behind.
  EXPECT_GE(p.update(-20, 0, 21, 3), s0 + 10 - PathProgress::kMaxBehind_m);
}

TEST(PathProgress, RemainingTimeUsesTheObservedRate) {
  const auto path = mission_path(paper_mission());
  ASSERT_TRUE(path);
  PathProgress p(*path);
  // Nominal speed before enough progress is seen.
  const Eigen::Vector3d q0 = path->at(100);
  p.update(q0.x(), q0.y(), q0.z(), 0);
  EXPECT_NEAR(p.remaining_s(10), (path->length_m() - 100) / 10, 1e-9);
  EXPECT_TRUE(std::isnan(p.remaining_s(0)));
  // 40 m in 10 s observed (4 m/s: e.g. a slower drone or time acceleration).
  for (int i = 1; i <= 10; ++i) {
    const Eigen::Vector3d q = path->at(100 + 4.0 * i);
    p.update(q.x(), q.y(), q.z(), i * 1'000'000'000LL);
  }
  EXPECT_NEAR(p.remaining_s(10), (path->length_m() - 140) / 4, 1e-6);
}

TEST(ModelProgress, DronesGetProgressTrackAndRanges) {
  Model model;
  DroneView d;
  d.drone_id = "drone1";
  d.x_m = 0, d.y_m = 0, d.z_m = 0, d.stamp_ns = 10;
  model.set_drone(d);  // before the mission: no progress yet, but a track
  Snapshot s = model.snapshot(0);
  ASSERT_EQ(s.drones.size(), 1u);
  EXPECT_TRUE(std::isnan(s.drones[0].progress_m));
  EXPECT_EQ(s.drones[0].track.size(), 1u);

  model.set_mission(paper_mission());
  const auto path = mission_path(paper_mission());
  const Eigen::Vector3d q = path->at(30);
  d.x_m = q.x(), d.y_m = q.y(), d.z_m = q.z(), d.stamp_ns = 20;
  model.set_drone(d);
  d.x_m += 0.1;  // under the track step: not a new track point
  d.stamp_ns = 30;
  model.set_drone(d);
  s = model.snapshot(0);
  EXPECT_NEAR(s.drones[0].progress_m, 30, 0.2);  // 0.1 m east of s = 30
  EXPECT_NEAR(s.drones[0].path_length_m, path->length_m(), 1e-9);
  EXPECT_EQ(s.drones[0].track.size(), 2u);

  model.set_range("GD2", 500);
  model.set_range("GD2", 400);  // older: ignored
  s = model.snapshot(0);
  ASSERT_NE(s.find_gd("GD2"), nullptr);
  EXPECT_EQ(s.find_gd("GD2")->last_range_ns, 500);
  EXPECT_EQ(s.data_now_ns(), 500);
}

}  // namespace
}  // namespace uavloc::dashboard
