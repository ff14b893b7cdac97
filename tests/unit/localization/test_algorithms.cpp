// The paper's six algorithms and `robust`: exact geometry, degenerate inputs, bounded-noise
// property (trilateration within eps_L), Monte Carlo against the Cramer-Rao bound, arrival-order
// independence, NLoS outliers, the time-offset estimate and sharding.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <string>

#include "scan_fixture.hpp"
#include "uavloc/localization/algorithm.hpp"
#include "uavloc/localization/paper.hpp"
#include "uavloc/localization/robust.hpp"
#include "uavloc/localization/shard.hpp"
#include "uavloc/localization/time_offset.hpp"

namespace uavloc::localization {
namespace {

using testing::measure;
using testing::paper_gds;
using testing::scan_waypoints;

const char* const kAll[] = {"scan", "omni", "drbc", "drf", "ioc", "ioa", "robust", "lsq"};

AlgorithmParams exact_params() {
  AlgorithmParams p;
  p.gd_height_m = 1;
  p.eps_s_m = 0.10;
  return p;
}

Result run(std::string_view name, const std::vector<Measurement>& ms, const AlgorithmParams& p) {
  const AlgorithmInfo* a = find_algorithm(name);
  EXPECT_NE(a, nullptr) << name;
  return a->fn(ms, p);
}

std::string reason(const Result& r) {
  return localized(r) ? "" : std::get<NotLocalized>(r).reason;
}

TEST(Algorithms, RegistryHasThePapersSixRobustAndLsq) {
  for (const char* n : kAll) EXPECT_NE(find_algorithm(n), nullptr) << n;
  EXPECT_EQ(algorithms().size(), 8u);
}

// Exact measurements of every paper GD from the scan pattern: the exact constructions land on
// the GD. IoC and IoA return the centre of an area about Iw (1 m) wide, not the point itself.
TEST(Algorithms, ExactGeometryLocalizesEveryPaperGd) {
  const auto wps = scan_waypoints();
  const AlgorithmParams p = exact_params();
  for (const auto& gd : paper_gds()) {
    const auto ms = measure(wps, gd);
    for (const char* n : kAll) {
      const Result r = run(n, ms, p);
      ASSERT_TRUE(localized(r)) << n << " at (" << gd.x() << ", " << gd.y() << "): " << reason(r);
      const auto& e = std::get<Estimate>(r);
      const double err = (e.xy_m - gd.head<2>()).norm();
      // DRF's endpoints are only within tau of the circle, IoC/IoA return an area's centre.
      const bool approx = std::string(n) == "ioc" || std::string(n) == "ioa" ||
                          std::string(n) == "drf";
      EXPECT_LT(err, approx ? 1.0 : 1e-3) << n << " at (" << gd.x() << ", " << gd.y() << ")";
      EXPECT_TRUE(std::isfinite(e.bound_m) && e.bound_m > 0) << n;
      EXPECT_GE(e.measurements_used, 3u) << n;
    }
  }
}

// DRF exact: scans at x = 20, 32, 44 around a GD at (32, 0) cross the circle of radius 20 exactly
// at waypoints (12-16-20 triangles), so the chords' bisectors meet exactly at the GD.
TEST(Algorithms, DrfExactOnCircleWaypoints) {
  testing::ScanPlan plan{20, 44, -30, 30, 12, 1, 21};
  const Eigen::Vector3d gd(32, 0, 1);
  const auto ms = measure(scan_waypoints(plan), gd);
  AlgorithmParams p = exact_params();
  p.ground_tolerance_m = 0.01;
  const Result r = run("drf", ms, p);
  ASSERT_TRUE(localized(r)) << reason(r);
  EXPECT_LT((std::get<Estimate>(r).xy_m - gd.head<2>()).norm(), 1e-3);
}

TEST(Algorithms, OneScanOnlyIsNotLocalized) {
  testing::ScanPlan plan;
  plan.x_min_m = plan.x_max_m = 10;  // a single vertical scan
  const auto ms = measure(scan_waypoints(plan), {30, 0, 1});
  for (const char* n : kAll) {
    const Result r = run(n, ms, exact_params());
    ASSERT_FALSE(localized(r)) << n;
    EXPECT_NE(reason(r).find("degenerate geometry"), std::string::npos) << n << ": " << reason(r);
  }
}

TEST(Algorithms, TooFewMeasurementsAreNotLocalized) {
  auto ms = measure(scan_waypoints(), {30, 0, 1});
  ms.resize(2);
  for (const char* n : kAll) {
    const Result r = run(n, ms, exact_params());
    ASSERT_FALSE(localized(r)) << n;
    EXPECT_EQ(reason(r).rfind("insufficient", 0), 0u) << n << ": " << reason(r);
  }
}

// d -> 0: every waypoint nearer than d_min (a tight pattern right above the GD).
TEST(Algorithms, GroundDistanceBelowDminIsNotLocalized) {
  testing::ScanPlan plan{27, 33, -3, 3, 2, 1, 21};
  const auto ms = measure(scan_waypoints(plan), {30, 0, 1});
  ASSERT_GE(ms.size(), 20u);
  for (const char* n : kAll) {
    const Result r = run(n, ms, exact_params());
    ASSERT_FALSE(localized(r)) << n;
    EXPECT_NE(reason(r).find("nearer than d_min"), std::string::npos) << n << ": " << reason(r);
  }
}

TEST(Algorithms, NoWaypointAtTargetDistanceIsNotLocalized) {
  AlgorithmParams p = exact_params();
  p.target_ground_m = 200;  // no scan comes that far within range
  const auto ms = measure(scan_waypoints(), {30, 0, 1});
  for (const char* n : {"scan", "drbc", "drf", "ioc", "ioa"}) {
    const Result r = run(n, ms, p);
    ASSERT_FALSE(localized(r)) << n;
    EXPECT_EQ(reason(r).rfind("insufficient", 0), 0u) << n << ": " << reason(r);
  }
}

// Property: slant errors bounded by eps_s (no GPS/altitude error) make every ground distance err
// by at most E_d, so a trilateration lies within eps_L = eps_d / sin(beta_min / 2).
TEST(Algorithms, BoundedNoiseTrilaterationStaysWithinEpsL) {
  const auto wps = scan_waypoints();
  AlgorithmParams p = exact_params();
  p.eps_s_m = 0.10;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> gx(-10, 70), gy(-40, 40), e(-p.eps_s_m, p.eps_s_m);
  int checked = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::Vector3d gd(gx(rng), gy(rng), 1);
    auto ms = measure(wps, gd);
    for (auto& m : ms) {
      m.slant_m += e(rng);
      m.ground_m = ground_distance_m(m.slant_m, m.waypoint_m.z(), gd.z());
    }
    for (const char* n : {"scan", "omni"}) {
      const Result r = run(n, ms, p);
      if (!localized(r)) {
        ADD_FAILURE() << n << " at (" << gd.x() << ", " << gd.y() << "): " << reason(r);
        continue;
      }
      const auto& est = std::get<Estimate>(r);
      EXPECT_LE((est.xy_m - gd.head<2>()).norm(), est.bound_m)
          << n << " at (" << gd.x() << ", " << gd.y() << ")";
      ++checked;
    }
  }
  EXPECT_EQ(checked, 120);
}

// Monte Carlo: white Gaussian slant noise, all measurements: robust's RMSE reaches the CRB.
TEST(Algorithms, RobustRmseWithinCramerRaoBoundOnWhiteNoise) {
  testing::ScanPlan plan;  // the GD sees ~40 measurements within 25 m
  const auto wps = scan_waypoints(plan);
  const Eigen::Vector3d gd(33, 4, 1);
  const double sigma = 0.3;
  AlgorithmParams p = exact_params();
  p.eps_s_m = 2 * sigma;  // sigma_s = eps_s / 2
  p.robust_loss_scale = 3;  // Gaussian noise: the loss should rarely engage
  double se = 0, crb2 = 0;
  const int trials = 300;
  size_t n_used = 0;
  for (int t = 0; t < trials; ++t) {
    const auto ms = measure(wps, gd, 25, sigma, 1000 + static_cast<unsigned>(t));
    const Result r = run("robust", ms, p);
    ASSERT_TRUE(localized(r)) << reason(r);
    const auto& e = std::get<Estimate>(r);
    se += (e.xy_m - gd.head<2>()).squaredNorm();
    crb2 += e.crb_m * e.crb_m;
    n_used = e.measurements_used;
  }
  ASSERT_GE(n_used, 20u);
  const double rmse = std::sqrt(se / trials), crb = std::sqrt(crb2 / trials);
  RecordProperty("rmse_m", std::to_string(rmse));
  RecordProperty("crb_m", std::to_string(crb));
  EXPECT_LE(rmse, 1.2 * crb) << "rmse " << rmse << " crb " << crb;
  EXPECT_GE(rmse, 0.7 * crb) << "rmse " << rmse << " crb " << crb;  // the CRB is a lower bound
}

// The CRB of three waypoints 120 degrees apart at equal distance is sigma / sin 60 (algorithms.md).
TEST(Algorithms, CramerRaoBoundOfASymmetricTriple) {
  AlgorithmParams p = exact_params();
  p.gd_height_m = 0;
  p.eps_s_m = 0.2;  // sigma 0.1
  std::vector<Measurement> ms;
  for (int i = 0; i < 3; ++i) {
    const double a = i * 2 * M_PI / 3;
    ms.push_back(testing::measurement_of({20 * std::cos(a), 20 * std::sin(a), 0}, {0, 0, 0}, 20));
  }
  EXPECT_NEAR(cramer_rao_bound_m(ms, {0, 0}, p), 0.1 / std::sin(M_PI / 3), 1e-9);
}

TEST(Algorithms, NlosOutliersBarelyMoveRobust) {
  const auto wps = scan_waypoints();
  const Eigen::Vector3d gd(30, 0, 1);
  auto ms = measure(wps, gd, 60, 0.05, 7);
  std::mt19937 rng(3);
  for (size_t i = 0; i < ms.size(); i += 8) {  // 12 % of the ranges 3..8 m too long
    ms[i].slant_m += 3 + 5 * std::uniform_real_distribution<double>(0, 1)(rng);
    ms[i].ground_m = ground_distance_m(ms[i].slant_m, ms[i].waypoint_m.z(), 1);
  }
  const auto rob = std::get<Estimate>(run("robust", ms, exact_params()));
  const auto plain = std::get<Estimate>(run("lsq", ms, exact_params()));
  const double e_rob = (rob.xy_m - gd.head<2>()).norm(), e_lsq = (plain.xy_m - gd.head<2>()).norm();
  EXPECT_LT(e_rob, 0.15);
  EXPECT_LT(e_rob, 0.5 * e_lsq) << "robust " << e_rob << " lsq " << e_lsq;
}

TEST(Algorithms, AnyArrivalOrderGivesTheSameEstimate) {
  const auto wps = scan_waypoints();
  const Eigen::Vector3d gd(47, -9, 1);
  const auto ms = measure(wps, gd, 60, 0.08, 11);
  auto shuffled = ms;
  std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(5));
  for (const char* n : kAll) {
    const Result a = run(n, ms, exact_params()), b = run(n, shuffled, exact_params());
    ASSERT_EQ(localized(a), localized(b)) << n;
    if (!localized(a)) continue;
    EXPECT_EQ(std::get<Estimate>(a).xy_m, std::get<Estimate>(b).xy_m) << n;
  }
}

TEST(Algorithms, GroundErrorBoundIsThePapersEd) {
  AlgorithmParams p;
  p.eps_s_m = 0.1;
  p.gamma_d_m = 0.8;
  p.gamma_h_m = 0.15;
  EXPECT_NEAR(ground_error_bound_m(20, 20, p), 0.8 + 0.15 + 0.1 * std::sqrt(2.0), 1e-12);
  EXPECT_TRUE(std::isinf(ground_error_bound_m(20, 0, p)));
}

TEST(Algorithms, MinLineAngle) {
  // Lines at 0, 60, 120 degrees through the origin: 60 each.
  EXPECT_NEAR(min_line_angle_rad({0, 0}, {1, 0}, {std::cos(M_PI / 3), std::sin(M_PI / 3)},
                                 {std::cos(2 * M_PI / 3), std::sin(2 * M_PI / 3)}),
              M_PI / 3, 1e-12);
  // Two waypoints on one line through the GD (opposite sides): angle 0.
  EXPECT_NEAR(min_line_angle_rad({0, 0}, {1, 0}, {-1, 0}, {0, 1}), 0, 1e-12);
}

// A GD's measurements stamped 80 ms late (the range really happened 80 ms before its stamp): the
// estimated offset recovers -80 ms from every GD's residuals together.
TEST(TimeOffset, RecoversAStampOffsetFromTheResiduals) {
  const auto wps = scan_waypoints();
  const double speed = 10, dt_true = -0.08;
  std::vector<std::vector<Measurement>> per_gd;
  for (const auto& gd : paper_gds()) {
    std::vector<Measurement> ms;
    for (size_t i = 0; i + 1 < wps.size(); ++i) {
      const Eigen::Vector3d v = (wps[i + 1] - wps[i]).normalized() * speed;
      // The range measured at waypoint i, attributed to the pose 80 ms later (its stamp).
      const Eigen::Vector3d at_stamp = wps[i] - v * dt_true;
      if ((wps[i].head<2>() - gd.head<2>()).norm() > 50) continue;
      Measurement m = testing::measurement_of(at_stamp, gd, (wps[i] - gd).norm());
      m.velocity_mps = v;
      m.stamp_ns = static_cast<int64_t>(i) * 100'000'000;
      ms.push_back(m);
    }
    per_gd.push_back(std::move(ms));
  }
  std::vector<GdMeasurements> in;
  for (const auto& ms : per_gd) in.push_back({ms, exact_params()});
  const auto t = estimate_time_offset(in, 0.5, 0.025);
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR(t->offset_s, dt_true, 0.005);
  EXPECT_LT(t->rss_m2, 0.01 * t->rss_at_zero_m2);
  EXPECT_EQ(t->gds, paper_gds().size());
}

TEST(Shard, ParsesAndPartitionsEveryGdExactlyOnce) {
  std::string err;
  EXPECT_FALSE(parse_shard("2/2", &err));
  EXPECT_NE(err.find("0..N-1"), std::string::npos);
  EXPECT_FALSE(parse_shard("1", &err));
  EXPECT_FALSE(parse_shard("0/0", &err));
  EXPECT_FALSE(parse_shard("a/2", &err));
  const auto s0 = parse_shard("0/3", &err), s1 = parse_shard("1/3", &err),
             s2 = parse_shard("2/3", &err);
  ASSERT_TRUE(s0 && s1 && s2);
  int counts[3] = {0, 0, 0};
  for (int i = 1; i <= 100; ++i) {
    const std::string id = "GD" + std::to_string(i);
    const int owners = s0->owns(id) + s1->owns(id) + s2->owns(id);
    EXPECT_EQ(owners, 1) << id;
    counts[0] += s0->owns(id);
    counts[1] += s1->owns(id);
    counts[2] += s2->owns(id);
  }
  for (int c : counts) EXPECT_GT(c, 15);  // spread, not all in one shard
  EXPECT_EQ(stable_hash("a"), 0xaf63dc4c8601ec8cull);  // FNV-1a 64 reference value
}

}  // namespace
}  // namespace uavloc::localization
