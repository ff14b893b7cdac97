// Position errors per source: switchable, bounds, correlation time, white mode, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "uavloc/sim/error_sources.hpp"

namespace uavloc::sim {
namespace {

double autocorrelation(const std::vector<double>& v, size_t lag) {
  double c0 = 0, c1 = 0;
  for (size_t i = 0; i + lag < v.size(); ++i) {
    c0 += v[i] * v[i];
    c1 += v[i] * v[i + lag];
  }
  return c1 / c0;
}

TEST(PositionErrors, PaperModelBoundsAndCorrelationTimes) {
  ErrorParams p;  // gamma_d 0.8, gamma_h 0.15, tau 30 s / 10 s
  PositionErrors e(p, 5);
  std::vector<double> x, z;
  int xy_in = 0, z_in = 0, n = 0;
  for (int i = 0; i < 1'000'000; ++i) {
    const Eigen::Vector3d v = e.step(0.1);
    x.push_back(v.x());
    z.push_back(v.z());
    if (i % 600 == 0) {  // every 60 s: nearly independent samples
      ++n;
      xy_in += v.head<2>().norm() <= p.gamma_d_m;
      z_in += std::abs(v.z()) <= p.gamma_h_m;
    }
  }
  EXPECT_NEAR(static_cast<double>(xy_in) / n, 0.95, 4 * std::sqrt(0.95 * 0.05 / n));
  EXPECT_NEAR(static_cast<double>(z_in) / n, 0.95, 4 * std::sqrt(0.95 * 0.05 / n));
  EXPECT_NEAR(autocorrelation(x, 300), std::exp(-1.0), 0.08);  // lag 30 s = tau_gps
  EXPECT_NEAR(autocorrelation(z, 100), std::exp(-1.0), 0.05);  // lag 10 s = tau_baro
}

TEST(PositionErrors, WhiteModeIsUncorrelatedWithTheSameSpread) {
  ErrorParams p;
  p.mode = NoiseMode::kWhite;
  PositionErrors e(p, 6);
  std::vector<double> x;
  int xy_in = 0;
  constexpr int n = 200000;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d v = e.step(0.1);
    x.push_back(v.x());
    xy_in += v.head<2>().norm() <= p.gamma_d_m;
  }
  EXPECT_NEAR(autocorrelation(x, 1), 0, 0.01);
  EXPECT_NEAR(static_cast<double>(xy_in) / n, 0.95, 0.003);
}

TEST(PositionErrors, EachSourceSwitchesOffAloneAndStreamsAreIndependent) {
  ErrorParams all;
  ErrorParams no_gps = all;
  no_gps.gps = false;
  ErrorParams none = all;
  none.mode = NoiseMode::kNone;
  PositionErrors a(all, 9), b(no_gps, 9), c(none, 9);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d va = a.step(0.1), vb = b.step(0.1), vc = c.step(0.1);
    EXPECT_EQ(vb.x(), 0);
    EXPECT_EQ(vb.y(), 0);
    EXPECT_EQ(va.z(), vb.z());  // the baro's sequence does not depend on the GPS being on
    EXPECT_EQ(vc, Eigen::Vector3d::Zero());
  }
}

TEST(PositionErrors, DeterministicForASeed) {
  ErrorParams p;
  PositionErrors a(p, 42), b(p, 42), c(p, 43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d va = a.step(0.1), vb = b.step(0.1), vc = c.step(0.1);
    EXPECT_EQ(va, vb);
    differs |= va != vc;
  }
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace uavloc::sim
