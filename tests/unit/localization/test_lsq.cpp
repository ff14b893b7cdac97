// `lsq` on synthetic scan data: exact, noisy (with a check of the reported covariance against a
// Monte Carlo), degenerate, insufficient and the d_min filter.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <random>

#include "scan_fixture.hpp"
#include "uavloc/localization/lsq.hpp"

namespace uavloc::localization {
namespace {

using testing::measure;
using testing::measurement_of;
using testing::paper_gds;
using testing::scan_waypoints;

AlgorithmParams params_for(const Eigen::Vector3d& gd) {
  AlgorithmParams p;
  p.gd_height_m = gd.z();
  p.min_ground_distance_m = 5;
  p.eps_s_m = 0.10;
  return p;
}

Estimate expect_localized(const Result& r) {
  if (const auto* nl = std::get_if<NotLocalized>(&r))
    ADD_FAILURE() << "not localized: " << nl->reason;
  const auto* e = std::get_if<Estimate>(&r);
  return e ? *e : Estimate{};
}

TEST(Lsq, ExactScanDataGivesTheTruePositionForEveryPaperGd) {
  const auto waypoints = scan_waypoints();
  for (const Eigen::Vector3d& gd : paper_gds()) {
    const auto ms = measure(waypoints, gd);
    size_t far_enough = 0;
    for (const auto& m : ms) far_enough += m.ground_m >= 5 ? 1 : 0;
    const Result r = lsq(ms, params_for(gd));
    const Estimate e = expect_localized(r);
    EXPECT_LT((e.xy_m - gd.head<2>()).norm(), 1e-6) << gd.transpose();
    EXPECT_EQ(e.measurements_used, far_enough);
    // GDs on a scan line (x = 0, 30, 60) are overflown: their nearest measurements are dropped.
    if (std::fmod(gd.x(), 10) == 0) {
      EXPECT_LT(far_enough, ms.size());
    }
    EXPECT_TRUE(e.cov_m2.allFinite());
    EXPECT_GT(e.bound_m, 0);            // floored sigma: exact data still reports an error
    EXPECT_LT(e.rms_residual_m, 1e-6);
  }
}

TEST(Lsq, ThreeExactMeasurementsAreLocalizedWithTheFlooredSigma) {
  const Eigen::Vector3d gd(10, 5, 1);
  const std::vector<Eigen::Vector3d> ws{{-10, -10, 21}, {30, -10, 21}, {10, 30, 21}};
  std::vector<Measurement> ms;
  for (const auto& w : ws) ms.push_back(measurement_of(w, gd, (w - gd).norm()));
  AlgorithmParams p = params_for(gd);
  const Estimate e = expect_localized(lsq(ms, p));
  EXPECT_LT((e.xy_m - gd.head<2>()).norm(), 1e-6);
  EXPECT_EQ(e.measurements_used, 3u);
  // sigma = eps_s / 2 exactly, so doubling eps_s doubles the bound.
  p.eps_s_m = 0.2;
  const Estimate e2 = expect_localized(lsq(ms, p));
  EXPECT_NEAR(e2.bound_m, 2 * e.bound_m, 1e-9 * e.bound_m);
}

TEST(Lsq, NoisySlantsGiveDecimetreAccuracy) {
  const auto waypoints = scan_waypoints();
  for (const Eigen::Vector3d& gd : paper_gds()) {
    const auto ms = measure(waypoints, gd, 60, 0.05, 1234);
    const Estimate e = expect_localized(lsq(ms, params_for(gd)));
    EXPECT_LT((e.xy_m - gd.head<2>()).norm(), 0.2) << gd.transpose();
    EXPECT_GT(e.rms_residual_m, 0.03);
    EXPECT_LT(e.rms_residual_m, 0.07);
  }
}

TEST(Lsq, ReportedCovarianceMatchesTheScatterOverManyFlights) {
  // Sparse geometry (every 4th waypoint of two scans) so the scatter is large enough to measure.
  const Eigen::Vector3d gd(15, 0, 1);
  std::vector<Eigen::Vector3d> ws;
  for (const auto& w : scan_waypoints())
    if ((w.x() == 0 || w.x() == 30) && static_cast<int>(w.y()) % 4 == 0) ws.push_back(w);
  constexpr int kRuns = 400;
  constexpr double kSigma = 0.05;
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero(), reported = Eigen::Matrix2d::Zero();
  int inside_bound = 0;
  for (int run = 0; run < kRuns; ++run) {
    const auto ms = measure(ws, gd, 60, kSigma, static_cast<unsigned>(1000 + run));
    const Estimate e = expect_localized(lsq(ms, params_for(gd)));
    const Eigen::Vector2d err = e.xy_m - gd.head<2>();
    scatter += err * err.transpose() / kRuns;
    reported += e.cov_m2 / kRuns;
    inside_bound += err.norm() <= e.bound_m ? 1 : 0;
  }
  // Sample covariance of 400 runs: within ~15 % of the true one; allow 25 %.
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(scatter(i, i), reported(i, i), 0.25 * reported(i, i));
  EXPECT_GE(inside_bound, kRuns * 90 / 100);  // bound_m is a >= 95 % radius
}

TEST(Lsq, OneScanIsDegenerate) {
  const Eigen::Vector3d gd(15, 0, 1);
  std::vector<Eigen::Vector3d> ws;
  for (const auto& w : scan_waypoints())
    if (w.x() == 10) ws.push_back(w);
  ASSERT_GT(ws.size(), 50u);
  const Result r = lsq(measure(ws, gd), params_for(gd));
  const auto* nl = std::get_if<NotLocalized>(&r);
  ASSERT_NE(nl, nullptr);
  EXPECT_EQ(nl->reason.rfind("degenerate geometry", 0), 0u) << nl->reason;
  EXPECT_LE(nl->reason.size(), 127u);

  // GPS-like lateral jitter of a few centimetres does not make one scan localizable.
  std::mt19937 rng(7);
  std::normal_distribution<double> jitter(0, 0.05);
  for (auto& w : ws) w.x() += jitter(rng);
  const Result jittered = lsq(measure(ws, gd), params_for(gd));
  ASSERT_TRUE(std::holds_alternative<NotLocalized>(jittered));
  EXPECT_EQ(std::get<NotLocalized>(jittered).reason.rfind("degenerate geometry", 0), 0u);
}

TEST(Lsq, DetectsTheMirrorAmbiguityBeyondTheSpreadCheck) {
  // One scan with millimetre zigzag: the linear system is not singular and, with the spread check
  // switched off, only the mirror refit can tell that (x, y) and its mirror fit equally well.
  const Eigen::Vector3d gd(15, 0, 1);
  std::vector<Eigen::Vector3d> ws;
  int k = 0;
  for (const auto& w : scan_waypoints())
    if (w.x() == 10) ws.emplace_back(w.x() + (k++ % 2 ? 1e-3 : -1e-3), w.y(), w.z());
  AlgorithmParams p = params_for(gd);
  p.min_spread_m = 0;
  p.min_spread_ratio = 0;
  const Result r = lsq(measure(ws, gd), p);
  ASSERT_TRUE(std::holds_alternative<NotLocalized>(r));
  const std::string& why = std::get<NotLocalized>(r).reason;
  EXPECT_EQ(why.rfind("degenerate geometry: (", 0), 0u) << why;
  EXPECT_NE(why.find("mirror"), std::string::npos) << why;
  EXPECT_LE(why.size(), 127u);
  // The same zigzag plus a second scan is unambiguous.
  for (const auto& w : scan_waypoints())
    if (w.x() == 30) ws.push_back(w);
  const Estimate e = expect_localized(lsq(measure(ws, gd), p));
  EXPECT_LT((e.xy_m - gd.head<2>()).norm(), 1e-6);
}

TEST(Lsq, FewerThanThreeMeasurementsAreInsufficient) {
  const Eigen::Vector3d gd(0, 0, 1);
  for (size_t n : {0u, 1u, 2u}) {
    std::vector<Measurement> ms;
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d w(20.0 * static_cast<double>(i) - 10, 15, 21);
      ms.push_back(measurement_of(w, gd, (w - gd).norm()));
    }
    const Result r = lsq(ms, params_for(gd));
    const auto* nl = std::get_if<NotLocalized>(&r);
    ASSERT_NE(nl, nullptr) << n;
    EXPECT_EQ(nl->reason.rfind("insufficient", 0), 0u) << nl->reason;
    EXPECT_EQ(nl->measurements_usable, n);
  }
}

TEST(Lsq, DropsMeasurementsNearerThanDmin) {
  const Eigen::Vector3d gd(10, 5, 1);
  std::vector<Measurement> ms;
  for (const Eigen::Vector3d& w : {Eigen::Vector3d(-10, -10, 21), Eigen::Vector3d(30, -10, 21),
                                  Eigen::Vector3d(10, 30, 21), Eigen::Vector3d(-15, 20, 21)})
    ms.push_back(measurement_of(w, gd, (w - gd).norm()));
  // Nearly overhead (ground distance 2 m) with the slant error the h/d blow-up makes harmful.
  const Eigen::Vector3d overhead(12, 5, 21);
  ms.push_back(measurement_of(overhead, gd, (overhead - gd).norm() + 0.5));
  AlgorithmParams p = params_for(gd);
  const Estimate e = expect_localized(lsq(ms, p));
  EXPECT_EQ(e.measurements_used, 4u);
  EXPECT_LT((e.xy_m - gd.head<2>()).norm(), 1e-6);
  // Without the filter the bad measurement is used and pulls the estimate away.
  p.min_ground_distance_m = 0;
  const Estimate unfiltered = expect_localized(lsq(ms, p));
  EXPECT_EQ(unfiltered.measurements_used, 5u);
  EXPECT_GT((unfiltered.xy_m - gd.head<2>()).norm(), 1e-2);
  // With d_min above every ground distance nothing is left.
  p.min_ground_distance_m = 100;
  const Result none = lsq(ms, p);
  ASSERT_TRUE(std::holds_alternative<NotLocalized>(none));
  const std::string& why = std::get<NotLocalized>(none).reason;
  EXPECT_NE(why.find("5 nearer than d_min 100.0 m"), std::string::npos) << why;
}

TEST(Lsq, ReportsDivergenceWhenGaussNewtonDoesNotConverge) {
  const Eigen::Vector3d gd(15, 0, 1);
  const auto ms = measure(scan_waypoints(), gd, 60, 0.05, 99);
  AlgorithmParams p = params_for(gd);
  p.max_iterations = 1;  // the linear start is never within 1e-9 m of the noisy optimum
  const Result r = lsq(ms, p);
  ASSERT_TRUE(std::holds_alternative<NotLocalized>(r));
  const std::string& why = std::get<NotLocalized>(r).reason;
  EXPECT_EQ(why.rfind("diverged", 0), 0u) << why;
}

TEST(Lsq, SkipsNonFiniteMeasurements) {
  const Eigen::Vector3d gd(15, 0, 1);
  auto ms = measure(scan_waypoints(), gd);
  ms[3].waypoint_m.x() = std::numeric_limits<double>::quiet_NaN();
  ms[7].slant_m = std::numeric_limits<double>::infinity();
  const Estimate e = expect_localized(lsq(ms, params_for(gd)));
  EXPECT_LT((e.xy_m - gd.head<2>()).norm(), 1e-6);
}

// A constant offset on every range of a GD seen from one side moves lsq's estimate, and its
// residuals show only part of it (the correlation-aware region grows, not enough to be sure): with
// range_bias_sigma_m the region carries it (and a common scale).
TEST(Lsq, TheRegionCarriesSystematicRangeErrors) {
  const Eigen::Vector3d gd(0, 0, 1);
  std::vector<Eigen::Vector3d> one_side;
  for (const auto& w : scan_waypoints())
    if (w.x() > 5 && w.x() < 45) one_side.push_back(w + Eigen::Vector3d(-20, -20, 0));
  auto ms = measure(one_side, gd, 45);
  for (auto& m : ms) {
    m.slant_m += 0.10;
    m.ground_m = ground_distance_m(m.slant_m, m.waypoint_m.z(), gd.z());
  }
  AlgorithmParams p = params_for(gd);
  const Estimate plain = expect_localized(lsq(ms, p));
  p.range_bias_sigma_m = 0.05;
  p.range_scale_sigma = 0.005;
  const Estimate carried = expect_localized(lsq(ms, p));
  EXPECT_EQ(plain.xy_m, carried.xy_m);  // the estimate is the same, the region is not
  const Eigen::Vector2d e = carried.xy_m - gd.head<2>();
  EXPECT_GT(e.norm(), 0.03) << "the offset must move a one-sided estimate";
  EXPECT_GT(e.transpose() * plain.cov_m2.inverse() * e, 1.0);  // well outside its 1-sigma ellipse
  EXPECT_LT(e.transpose() * carried.cov_m2.inverse() * e, 1.0);
  EXPECT_GT(carried.bound_m, plain.bound_m);
}

// Waypoint errors that drift in time (a GPS error correlated over tens of seconds) move successive
// measurements alike, which the classic sigma^2 (J^T J)^-1 takes for independent errors: the
// region grows from the residuals' correlation in time (Newey-West), while the very same errors
// shuffled in time leave it near the classic one.
TEST(Lsq, TheRegionGrowsWhenTheResidualsAreCorrelatedInTime) {
  const Eigen::Vector3d gd(15, 0, 1);
  const auto clean = measure(scan_waypoints(), gd, 40, 0.02, 5);
  ASSERT_GT(clean.size(), 200u);
  std::vector<Eigen::Vector2d> drift;
  for (const Measurement& m : clean) {
    const double t = static_cast<double>(m.stamp_ns) * 1e-9;
    drift.emplace_back(0.3 * std::sin(2 * M_PI * t / 40), 0.3 * std::cos(2 * M_PI * t / 30));
  }
  auto with = [&](const std::vector<Eigen::Vector2d>& errors) {
    std::vector<Measurement> ms = clean;
    for (size_t i = 0; i < ms.size(); ++i) {
      ms[i].waypoint_m.head<2>() += errors[i];
      ms[i].ground_m = ground_distance_m(ms[i].slant_m, ms[i].waypoint_m.z(), gd.z());
    }
    return ms;
  };
  std::vector<Eigen::Vector2d> shuffled = drift;
  std::mt19937 rng(11);
  std::shuffle(shuffled.begin(), shuffled.end(), rng);
  const AlgorithmParams p = params_for(gd);  // gamma_d 0: the fit's own part alone
  const Estimate correlated = expect_localized(lsq(with(drift), p));
  const Estimate independent = expect_localized(lsq(with(shuffled), p));
  EXPECT_GT(correlated.cov_m2.trace(), 3 * independent.cov_m2.trace());
  const Eigen::Vector2d e = correlated.xy_m - gd.head<2>();
  EXPECT_LT(e.transpose() * correlated.cov_m2.inverse() * e, 5.991) << e.transpose();

  // Independent errors: the classic covariance, up to the estimator's own noise.
  const auto ms = with(shuffled);
  double rss = 0;
  Eigen::Matrix2d jtj = Eigen::Matrix2d::Zero();
  const Eigen::Vector3d at(independent.xy_m.x(), independent.xy_m.y(), gd.z());
  size_t n = 0;
  for (const Measurement& m : ms) {
    if (m.ground_m < p.min_ground_distance_m) continue;
    const Eigen::Vector3d d = at - m.waypoint_m;
    const double r = d.norm() - m.slant_m;
    rss += r * r;
    const Eigen::Vector2d j = d.head<2>() / d.norm();
    jtj += j * j.transpose();
    ++n;
  }
  const Eigen::Matrix2d classic = rss / static_cast<double>(n - 2) * jtj.inverse();
  EXPECT_LT(independent.cov_m2.trace(), 1.6 * classic.trace());
  EXPECT_GE(independent.cov_m2.trace(), classic.trace() * (1 - 1e-9));
}

TEST(Registry, FindsAlgorithmsByName) {
  const AlgorithmInfo* a = find_algorithm("lsq");
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->fn, &lsq);
  EXPECT_EQ(find_algorithm("nope"), nullptr);
  ASSERT_FALSE(algorithms().empty());
  for (const auto& info : algorithms()) EXPECT_EQ(find_algorithm(info.name), &info);
}

}  // namespace
}  // namespace uavloc::localization
