// The A2G link model: the paper's P(LoS) table, range limits, NLoS bias, dropouts.
#include <gtest/gtest.h>

#include <cmath>

#include "uavloc/sim/link_model.hpp"

namespace uavloc::sim {
namespace {

TEST(LosProbability, ReproducesThePapersTable) {
  struct Row {
    double alpha_deg, sub, urb, den, hig;
  };
  const Row rows[] = {{80, 1, 1, 1, 1}, {60, 1, 1, 1, 0.6}, {45, 1, 0.97, 0.85, 0.30},
                      {26.5, 1, 0.75, 0.30, 0.05}, {20, 1, 0.40, 0.20, 0.0}};
  for (const auto& r : rows) {
    EXPECT_NEAR(los_probability(r.alpha_deg, Environment::kSuburban), r.sub, 1e-12) << r.alpha_deg;
    EXPECT_NEAR(los_probability(r.alpha_deg, Environment::kUrban), r.urb, 1e-12) << r.alpha_deg;
    EXPECT_NEAR(los_probability(r.alpha_deg, Environment::kDense), r.den, 1e-12) << r.alpha_deg;
    EXPECT_NEAR(los_probability(r.alpha_deg, Environment::kHighrise), r.hig, 1e-12) << r.alpha_deg;
  }
}

TEST(LosProbability, MonotoneInElevationAndOrderedByEnvironment) {
  for (auto env : {Environment::kSuburban, Environment::kUrban, Environment::kDense, Environment::kHighrise}) {
    double prev = -1;
    for (double a = 0; a <= 90; a += 0.5) {
      const double p = los_probability(a, env);
      EXPECT_GE(p, prev - 1e-12) << a;
      EXPECT_GE(p, 0);
      EXPECT_LE(p, 1);
      prev = p;
    }
  }
  for (double a = 0; a <= 90; a += 5) {
    EXPECT_GE(los_probability(a, Environment::kSuburban), los_probability(a, Environment::kUrban));
    EXPECT_GE(los_probability(a, Environment::kUrban), los_probability(a, Environment::kDense));
    EXPECT_GE(los_probability(a, Environment::kDense), los_probability(a, Environment::kHighrise));
    EXPECT_EQ(los_probability(a, Environment::kOpen), 1.0);
  }
  // Below the table's 20 deg links are mixed even in sub-urban areas.
  EXPECT_LT(los_probability(10, Environment::kSuburban), 0.9);
  EXPECT_GT(los_probability(10, Environment::kSuburban), 0.3);
}

// The sampled LoS frequency per elevation matches P(LoS) (ranges short enough to exist either way).
TEST(RangeModel, LosFrequencyPerElevationWithinTolerance) {
  RangeModelParams p;
  p.environment = Environment::kUrban;
  p.eps_s_m = 0;
  const RangeModel m(p);
  Rng rng(11);
  for (double a : {20.0, 26.5, 35.0, 45.0, 60.0}) {
    int los = 0;
    constexpr int n = 40000;
    for (int i = 0; i < n; ++i) los += m.measure(20, a, rng)->los;
    const double expected = los_probability(a, Environment::kUrban);
    const double tol = 4 * std::sqrt(expected * (1 - expected) / n) + 1e-9;
    EXPECT_NEAR(static_cast<double>(los) / n, expected, tol) << a;
  }
}

TEST(RangeModel, NlosLimitedTo35mLosTo60mAndPositivelyBiased) {
  RangeModelParams p;
  p.environment = Environment::kDense;
  p.eps_s_m = 0;
  p.nlos_bias_m = 0.5;
  const RangeModel m(p);
  Rng rng(12);
  int nlos_beyond_35 = 0, los_beyond_35 = 0, beyond_60 = 0, nlos = 0;
  double bias_sum = 0;
  for (int i = 0; i < 60000; ++i) {
    const double slant = 10 + (i % 60);  // 10 .. 69 m
    RangeLoss why{};
    const auto r = m.measure(slant, 30, rng, &why);
    if (!r) {
      EXPECT_EQ(why, RangeLoss::kOutOfRange);
      continue;
    }
    beyond_60 += slant > 60;
    if (r->los) {
      EXPECT_EQ(r->slant_m, slant);
      los_beyond_35 += slant > 35;
    } else {
      ++nlos;
      nlos_beyond_35 += slant > 35;
      EXPECT_GE(r->bias_m, 0);
      EXPECT_DOUBLE_EQ(r->slant_m, slant + r->bias_m);
      bias_sum += r->bias_m;
    }
  }
  EXPECT_EQ(beyond_60, 0);
  EXPECT_EQ(nlos_beyond_35, 0);
  EXPECT_GT(los_beyond_35, 0);
  ASSERT_GT(nlos, 5000);
  EXPECT_NEAR(bias_sum / nlos, 0.5, 0.03);
}

TEST(RangeModel, DropoutRateAndInstrumentalBound) {
  RangeModelParams p;
  p.environment = Environment::kOpen;
  p.dropout_probability = 0.2;
  p.eps_s_m = 0.1;
  const RangeModel m(p);
  Rng rng(13);
  int dropped = 0;
  constexpr int n = 50000;
  for (int i = 0; i < n; ++i) {
    RangeLoss why{};
    const auto r = m.measure(30, 40, rng, &why);
    if (!r) {
      EXPECT_EQ(why, RangeLoss::kDropout);
      ++dropped;
      continue;
    }
    EXPECT_LE(std::abs(r->slant_m - 30), 0.1);
  }
  EXPECT_NEAR(static_cast<double>(dropped) / n, 0.2, 0.01);
}

TEST(RangeModel, WhiteInstrumentalErrorIsAnUntruncatedGaussian) {
  RangeModelParams p;
  p.environment = Environment::kOpen;
  p.eps_s_m = 0.1;
  p.white = true;
  const RangeModel m(p);
  Rng rng(14);
  double sum2 = 0;
  int beyond = 0;
  constexpr int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double e = m.measure(30, 40, rng)->slant_m - 30;
    sum2 += e * e;
    beyond += std::abs(e) > 0.1;
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.05, 0.001);
  EXPECT_NEAR(static_cast<double>(beyond) / n, 0.0455, 0.004);  // P(|z| > 2)
}

}  // namespace
}  // namespace uavloc::sim
