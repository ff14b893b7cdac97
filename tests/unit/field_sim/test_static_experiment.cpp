// The paper's static experiments: experimental ground error under the theoretical bound.
#include <gtest/gtest.h>

#include <cmath>

#include "uavloc/sim/static_experiment.hpp"

namespace uavloc::sim {
namespace {

ErrorParams paper_params(double h_m) {
  ErrorParams p;
  p.eps_s_m = 0.10;
  p.gamma_d_m = h_m == 10 ? 0.6 : h_m == 20 ? 0.8 : 1.2;
  p.gamma_h_m = h_m == 10 ? 0.1 : h_m == 20 ? 0.15 : 0.2;
  return p;
}

TEST(StaticExperiment, TheoreticalErrorIsThePapersEquation) {
  const ErrorParams p = paper_params(20);
  EXPECT_NEAR(theoretical_ground_error(StaticSource::kInstrumental, 20, 10, p), 0.1 * std::sqrt(5.0), 1e-12);
  EXPECT_NEAR(theoretical_ground_error(StaticSource::kRolling, 20, 10, p), 0.8, 1e-12);
  EXPECT_NEAR(theoretical_ground_error(StaticSource::kAltitude, 20, 10, p), 0.3, 1e-12);
  EXPECT_NEAR(theoretical_ground_error(StaticSource::kCombined, 20, 10, p), 0.8 + 0.3 + 0.1 * std::sqrt(5.0), 1e-12);
}

// For each source at the paper's three altitudes and ground distances from d = h / 2 on: the
// experimental ground error is under Eq. (Ed) in >= 95 % of the samples. The altitude error is
// scaled to be within gamma_h exactly 95 % of the time and maps to the ground almost linearly
// (E ~ |e| h / d), so its fraction IS 95 % up to sampling: there the test allows 4 binomial sigmas.
TEST(StaticExperiment, GroundErrorUnderTheBoundIn95PercentOfSamples) {
  constexpr int n = 20000;
  const double tol = 4 * std::sqrt(0.95 * 0.05 / n);
  uint64_t seed = 100;
  for (double h : {10.0, 20.0, 30.0}) {
    const auto pts = run_static_experiment(h, {h / 2, h, 2 * h, 40}, paper_params(h), n, ++seed);
    ASSERT_EQ(pts.size(), 16u);
    for (const auto& pt : pts) {
      const double need = pt.source == StaticSource::kAltitude ? 0.95 - tol : 0.95;
      EXPECT_GE(pt.within_fraction, need) << to_string(pt.source) << " h " << h << " d " << pt.d_m;
      EXPECT_GT(pt.mean_m, 0);
      EXPECT_LT(pt.mean_m, pt.theoretical_m);
    }
  }
}

TEST(StaticExperiment, ErrorGrowsWhenTheDroneIsAboveTheGd) {
  // The paper's first takeaway: E_d grows as h / d grows (instrumental and altitude parts).
  const ErrorParams p = paper_params(30);
  Rng rng(3);
  const auto near = run_static_point(StaticSource::kInstrumental, 30, 5, p, 5000, rng);
  const auto far = run_static_point(StaticSource::kInstrumental, 30, 30, p, 5000, rng);
  EXPECT_GT(near.mean_m, 2 * far.mean_m);
}

TEST(StaticExperiment, NoErrorWhenEverySourceIsOff) {
  ErrorParams p = paper_params(20);
  p.mode = NoiseMode::kNone;
  Rng rng(4);
  const auto pt = run_static_point(StaticSource::kCombined, 20, 10, p, 100, rng);
  EXPECT_NEAR(pt.mean_m, 0, 1e-9);
  EXPECT_EQ(pt.theoretical_m, 0);
}

}  // namespace
}  // namespace uavloc::sim
