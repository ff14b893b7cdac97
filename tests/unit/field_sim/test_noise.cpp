// The error processes' statistics: bounds respected, 95 % scaling, correlation time.
#include <gtest/gtest.h>

#include <vector>

#include "uavloc/sim/noise.hpp"

namespace uavloc::sim {
namespace {

TEST(Noise, UwbErrorIsZeroMeanAndWithinEpsS) {
  Rng rng(1);
  const TruncatedGaussian g(0.05, 0.10);
  double sum = 0, sum2 = 0, worst = 0;
  constexpr int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double v = g.draw(rng);
    sum += v;
    sum2 += v * v;
    worst = std::max(worst, std::abs(v));
  }
  EXPECT_LE(worst, 0.10);
  EXPECT_NEAR(sum / n, 0, 1e-3);
  // A sigma-0.05 Gaussian truncated at 2 sigma has standard deviation 0.88 sigma.
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.05 * 0.880, 1e-3);
}

TEST(Noise, RollingErrorWithinGammaD95PercentOfTheTime) {
  Rng rng(2);
  const double gamma_d = 0.8;
  GaussMarkov x(sigma_2d_95(gamma_d), 30, rng), y(sigma_2d_95(gamma_d), 30, rng);
  int inside = 0, n = 0;
  for (int i = 0; i < 2'000'000; ++i) {
    const double ex = x.step(0.1, rng), ey = y.step(0.1, rng);
    if (i % 50 == 0) {  // every 5 s
      ++n;
      inside += std::hypot(ex, ey) <= gamma_d;
    }
  }
  EXPECT_NEAR(static_cast<double>(inside) / n, 0.95, 0.01);
}

TEST(Noise, GaussMarkovCorrelationTime) {
  Rng rng(3);
  GaussMarkov z(1.0, 10.0, rng);
  // Autocorrelation at lag tau is 1/e for a first-order Gauss-Markov process.
  std::vector<double> v;
  for (int i = 0; i < 2'000'000; ++i) v.push_back(z.step(0.1, rng));
  const size_t lag = 100;  // 10 s
  double c0 = 0, c1 = 0;
  for (size_t i = 0; i + lag < v.size(); ++i) {
    c0 += v[i] * v[i];
    c1 += v[i] * v[i + lag];
  }
  EXPECT_NEAR(c1 / c0, std::exp(-1.0), 0.05);
}

TEST(Noise, ZeroAccuracyMeansNoError) {
  Rng rng(4);
  EXPECT_EQ(TruncatedGaussian(0, 0).draw(rng), 0);
  GaussMarkov g(0, 10, rng);
  EXPECT_EQ(g.step(0.1, rng), 0);
}

}  // namespace
}  // namespace uavloc::sim
