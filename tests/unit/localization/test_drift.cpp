// The joint GPS-drift estimate (drift.hpp), robust on drift-corrected waypoints, the takeoff fix,
// shards, and the NLoS expectation of the error model (robust.hpp range_error).
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <functional>
#include <random>

#include "scan_fixture.hpp"
#include "uavloc/localization/drift.hpp"
#include "uavloc/localization/localizer.hpp"
#include "uavloc/localization/robust.hpp"

namespace uavloc::localization {
namespace {

constexpr double kTau_s = 30, kGammaD_m = 0.8;
constexpr int64_t kStepNs = 100'000'000;  // a waypoint every 0.1 s (10 m/s, Iw = 1 m)

// A flight over the paper's scan pattern with a Gauss-Markov drift (tau 30 s, gamma_d 0.8 m) on
// the reported positions and N(0, 5 cm) on the slants; every GD within 40 m is ranged at every
// waypoint. The waypoints the measurements carry are the REPORTED positions.
struct DriftFlight {
  std::vector<Eigen::Vector3d> gds = testing::paper_gds();
  std::vector<Eigen::Vector2d> drift;              // true drift per waypoint
  std::vector<std::vector<Measurement>> measured;  // per GD, canonical order
  AlgorithmParams params;

  // white_m: an independent N(0, white_m) per axis on each reported position besides the drift.
  explicit DriftFlight(unsigned seed, double drift_scale = 1, double noise_m = 0.05, double white_m = 0) {
    params.gamma_d_m = kGammaD_m;
    params.gamma_h_m = 0.15;
    params.eps_s_m = 0.10;
    params.robust_min_d_over_h = 1;
    const auto path = testing::scan_waypoints();
    std::mt19937 rng(seed);
    std::normal_distribution<double> n01(0, 1);
    const double sigma = rolling_sigma_m(params) * drift_scale;
    const double phi = std::exp(-0.1 / kTau_s);
    Eigen::Vector2d d(sigma * n01(rng), sigma * n01(rng));
    measured.resize(gds.size());
    for (size_t i = 0; i < path.size(); ++i) {
      if (i > 0) d = phi * d + sigma * std::sqrt(1 - phi * phi) * Eigen::Vector2d(n01(rng), n01(rng));
      drift.push_back(d);
      Eigen::Vector3d reported = path[i];
      reported.head<2>() += d;
      if (white_m > 0) reported.head<2>() += white_m * Eigen::Vector2d(n01(rng), n01(rng));
      for (size_t j = 0; j < gds.size(); ++j) {
        if ((path[i].head<2>() - gds[j].head<2>()).norm() > 40) continue;
        const double s = (path[i] - gds[j]).norm() + noise_m * n01(rng);
        Measurement m = testing::measurement_of(reported, gds[j], s, "GD" + std::to_string(j + 1));
        m.stamp_ns = static_cast<int64_t>(i) * kStepNs;
        measured[j].push_back(m);
      }
    }
  }
  std::vector<GdMeasurementsRef> refs() const {
    std::vector<GdMeasurementsRef> r;
    for (size_t j = 0; j < gds.size(); ++j) {
      AlgorithmParams p = params;
      p.gd_height_m = gds[j].z();
      r.push_back({measured[j].front().gd_id, measured[j], p});
    }
    return r;
  }
  // Every measured slant of GD j becomes f(j, slant) (a systematic range error), ground distances
  // recomputed.
  template <class F>
  void distort_slants(F f) {
    for (size_t j = 0; j < gds.size(); ++j)
      for (Measurement& m : measured[j]) {
        m.slant_m = f(j, m.slant_m);
        m.ground_m = ground_distance_m(m.slant_m, m.waypoint_m.z(), gds[j].z());
      }
  }
  // The error of robust per GD, with (track) or without the drift correction.
  std::vector<Eigen::Vector2d> robust_errors(const DriftTrack* track) const {
    std::vector<Eigen::Vector2d> e;
    for (size_t j = 0; j < gds.size(); ++j) {
      AlgorithmParams p = params;
      p.gd_height_m = gds[j].z();
      std::vector<Measurement> ms = measured[j];
      if (track) {
        const GdDrift& g = track->gds.at(ms.front().gd_id);
        for (auto& m : ms) m = track->corrected(m, p.gd_height_m);
        p.drift_corrected = true;
        p.drift_sigma_xy_m = track->sigma_lin_m;
        p.drift_cov_m2 = g.common_cov_m2;
        p.drift_crb_m = std::sqrt(g.marginal_cov_m2.trace());
      }
      const Result r = robust(ms, p);
      EXPECT_TRUE(localized(r)) << ms.front().gd_id;
      if (localized(r)) e.push_back(std::get<Estimate>(r).xy_m - gds[j].head<2>());
    }
    return e;
  }
  // The drone on its take-off point before the flight: `n` samples 0.1 s apart ending at the
  // first waypoint, the drift then plus `white_m` noise, displaced by `offset`.
  GroundReference reference_at_start(size_t n = 1, double white_m = 0, Eigen::Vector2d offset = {0, 0},
                                     unsigned seed = 7) const {
    GroundReference r{"drone1", "before takeoff", {}, 0.01};
    std::mt19937 rng(seed);
    std::normal_distribution<double> n01(0, 1);
    for (size_t i = 0; i < n; ++i)
      r.samples.emplace_back(-static_cast<int64_t>(n - 1 - i) * kStepNs,
                             drift.front() + offset + white_m * Eigen::Vector2d(n01(rng), n01(rng)));
    return r;
  }
};

DriftParams drift_params() {
  DriftParams p;
  p.correlation_s = kTau_s;
  p.knot_spacing_s = 2;
  return p;
}

double rms(const std::vector<Eigen::Vector2d>& v, const Eigen::Vector2d& about = Eigen::Vector2d::Zero()) {
  double s = 0;
  for (const auto& e : v) s += (e - about).squaredNorm();
  return std::sqrt(s / static_cast<double>(v.size()));
}
Eigen::Vector2d mean(const std::vector<Eigen::Vector2d>& v) {
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  for (const auto& e : v) m += e;
  return m / static_cast<double>(v.size());
}

TEST(Drift, ExactDataWithoutDriftGivesExactPositionsAndZeroDrift) {
  const DriftFlight f(1, 0, 0);
  const auto track = estimate_drift(f.refs(), drift_params());
  ASSERT_TRUE(track);
  EXPECT_EQ(track->gds.size(), f.gds.size());
  for (size_t j = 0; j < f.gds.size(); ++j)
    EXPECT_LT((track->gds.at("GD" + std::to_string(j + 1)).xy_m - f.gds[j].head<2>()).norm(), 1e-3);
  for (const auto& k : track->drones.at("drone1").knots) EXPECT_LT(k.norm(), 1e-3);
  for (const auto& e : f.robust_errors(&*track)) EXPECT_LT(e.norm(), 1e-3);
}

// Without any absolute reference the correction removes what differs between GDs (each one's own
// share of the drift) and leaves a translation common to all, which is what the joint model's
// covariance says it cannot see.
TEST(Drift, CorrectionLeavesOnlyAnErrorCommonToAllGds) {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const DriftFlight f(seed);
    const auto track = estimate_drift(f.refs(), drift_params());
    ASSERT_TRUE(track) << seed;
    const auto raw = f.robust_errors(nullptr);
    const auto fixed = f.robust_errors(&*track);
    const double spread_raw = rms(raw, mean(raw)), spread_fixed = rms(fixed, mean(fixed));
    EXPECT_LT(spread_fixed, 0.05) << "seed " << seed;
    EXPECT_LT(spread_fixed, 0.5 * spread_raw) << "seed " << seed << " raw " << spread_raw;
    // The common part is what the model's marginal (not the conditional) covariance holds.
    const GdDrift& g = track->gds.at("GD5");
    EXPECT_GT(g.common_cov_m2.trace(), 4 * (g.marginal_cov_m2 - g.common_cov_m2).trace()) << seed;
  }
}

TEST(Drift, ATakeoffFixPinsTheCommonTranslationAndTheTrack) {
  double sum_fixed = 0, sum_raw = 0;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const DriftFlight f(seed);
    const GroundReference fix = f.reference_at_start();
    const auto track = estimate_drift(f.refs(), drift_params(), std::span(&fix, 1));
    ASSERT_TRUE(track) << seed;
    EXPECT_EQ(track->fixes, 1u);
    EXPECT_TRUE(track->referenced);
    const auto fixed = f.robust_errors(&*track);
    sum_fixed += rms(fixed);
    sum_raw += rms(f.robust_errors(nullptr));
    // The track follows the true drift along the whole flight.
    const DroneDrift& dd = track->drones.at("drone1");
    double se = 0, s0 = 0;
    for (size_t i = 0; i < f.drift.size(); ++i) {
      se += (dd.at(static_cast<int64_t>(i) * kStepNs) - f.drift[i]).squaredNorm();
      s0 += f.drift[i].squaredNorm();
    }
    EXPECT_LT(std::sqrt(se / s0), 0.55) << seed;  // (the model is learnt, not given)
    // The reported 95 % radius holds the error.
    for (size_t j = 0; j < fixed.size(); ++j) EXPECT_LT(fixed[j].norm(), 0.25) << seed << " GD" << j + 1;
  }
  EXPECT_LT(sum_fixed, 0.4 * sum_raw) << "fixed " << sum_fixed / 4 << " raw " << sum_raw / 4;
}

TEST(Drift, OffForWhiteErrorsOrASingleGd) {
  const DriftFlight f(1);
  DriftParams white = drift_params();
  white.correlation_s = 0;
  std::string why;
  EXPECT_FALSE(estimate_drift(f.refs(), white, {}, &why));
  EXPECT_NE(why.find("off"), std::string::npos) << why;
  const auto all = f.refs();
  EXPECT_FALSE(estimate_drift(std::span(all).first(1), drift_params(), {}, &why));
  EXPECT_NE(why.find("1 GDs localizable"), std::string::npos) << why;
  // A reference of a drone without measurements is ignored.
  const GroundReference other{"drone2", "before takeoff", {{0, {1, 1}}}, 0.01};
  const auto track = estimate_drift(all, drift_params(), std::span(&other, 1));
  ASSERT_TRUE(track);
  EXPECT_EQ(track->fixes, 0u);
  EXPECT_FALSE(track->referenced);
  EXPECT_FALSE(track->drones.count("drone2"));
  ASSERT_EQ(track->references.size(), 1u);
  EXPECT_FALSE(track->references[0].used);
}

// A white GPS (no drift at all, 0.25 m per axis per pose) with 30 s of ground samples: the
// evidence learns it (white part near the truth, Gauss-Markov level far below it), and robust on
// the corrected waypoints is as good as without correction, with regions that hold.
TEST(Drift, AWhiteGpsIsLearntAsWhite) {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const DriftFlight f(seed, 0, 0.05, 0.25);
    const GroundReference ref = f.reference_at_start(300, 0.25, {0, 0}, seed);
    std::string why;
    const auto track = estimate_drift(f.refs(), drift_params(), std::span(&ref, 1), &why);
    ASSERT_TRUE(track) << seed << " " << why;
    EXPECT_GT(track->model.white_sigma_m, 0.12) << seed << " " << track->note;
    EXPECT_LT(track->model.white_sigma_m, 0.5) << seed << " " << track->note;
    // Learnt as fast: white, or a "drift" decorrelating within a few knot intervals.
    EXPECT_TRUE(track->model.drift_sigma_m < 0.5 * track->model.white_sigma_m ||
                track->model.correlation_s <= 10)
        << seed << " " << track->note;
    const auto fixed = f.robust_errors(&*track);
    const auto raw = f.robust_errors(nullptr);
    EXPECT_LT(rms(fixed), 1.2 * rms(raw) + 0.01) << seed;
  }
}

// The paper's Gauss-Markov drift (tau 30 s) is learnt as a drift: its level well above the white
// part, a correlation time of the right order.
TEST(Drift, AGaussMarkovGpsIsLearntAsADrift) {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const DriftFlight f(seed);
    const GroundReference ref = f.reference_at_start(100, 0, {0, 0}, seed);
    const auto track = estimate_drift(f.refs(), drift_params(), std::span(&ref, 1));
    ASSERT_TRUE(track) << seed;
    EXPECT_GT(track->model.drift_sigma_m, 3 * track->model.white_sigma_m) << seed << " " << track->note;
    EXPECT_GE(track->model.correlation_s, 10) << seed << " " << track->note;
    EXPECT_LT(rms(f.robust_errors(&*track)), 0.15) << seed;
  }
}

// A Gauss-Markov GPS's references are the drift of those moments, not a constant offset; a biased
// GPS's are the offset. With references at both ends the evidence weighs the offset's level (a prior
// of the full level let the offset take half of each reference of a drifting GPS and move every
// GD): lower for the drift than for a real offset, never above the configured. Without a reference
// nothing observes the offset, and its level stays the configured.
TEST(Drift, TheConstantOffsetsLevelIsLearntWhereAReferenceObservesIt) {
  const double configured = rolling_sigma_m(DriftFlight(1).params);
  auto both_ends = [](const DriftFlight& f, const std::function<Eigen::Vector2d(int64_t)>& gps) {
    std::vector<GroundReference> refs(2);
    refs[0] = {"drone1", "before takeoff", {}, 0.01};
    refs[1] = {"drone1", "after landing", {}, 0.01};
    const int64_t t_end = static_cast<int64_t>(f.drift.size() - 1) * kStepNs;  // the last waypoint
    for (int i = 0; i < 100; ++i) {
      refs[0].samples.emplace_back(-i * kStepNs, gps(0));
      refs[1].samples.emplace_back(t_end + i * kStepNs, gps(t_end));
    }
    return refs;
  };
  double drifting = 0, biased = 0;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const DriftFlight f(seed);
    const auto track = estimate_drift(f.refs(), drift_params(),
                                      both_ends(f, [&](int64_t t) { return f.drift[static_cast<size_t>(t / kStepNs)]; }));
    ASSERT_TRUE(track) << seed;
    EXPECT_NE(track->note.find("constant offset"), std::string::npos) << track->note;
    EXPECT_LE(track->model.slow_sigma_m, configured) << seed;
    EXPECT_LT(rms(f.robust_errors(&*track)), 0.15) << seed << " " << track->note;
    drifting += track->model.slow_sigma_m / 3;
    const auto blind = estimate_drift(f.refs(), drift_params());
    ASSERT_TRUE(blind) << seed;
    EXPECT_DOUBLE_EQ(blind->model.slow_sigma_m, configured) << seed << " " << blind->note;

    DriftFlight b(seed, 0, 0.05);  // no drift: a constant offset of 0.43 m
    const Eigen::Vector2d offset(0.35, -0.25);
    for (size_t j = 0; j < b.gds.size(); ++j)
      for (Measurement& m : b.measured[j]) {
        m.waypoint_m.head<2>() += offset;
        m.ground_m = ground_distance_m(m.slant_m, m.waypoint_m.z(), b.gds[j].z());
      }
    const auto bt = estimate_drift(b.refs(), drift_params(), both_ends(b, [&](int64_t) { return offset; }));
    ASSERT_TRUE(bt) << seed;
    for (const auto& e : b.robust_errors(&*bt)) EXPECT_LT(e.norm(), 0.05) << seed << " " << bt->note;
    biased += bt->model.slow_sigma_m / 3;
  }
  EXPECT_LT(drifting, 0.8 * biased) << "drifting GPS: mean level " << drifting << ", biased " << biased;
}

// The drone launched 6 m from the take-off point the localizer was told: the reference cannot be
// GPS error; it is dropped and said so, and the estimates are not pulled 6 m.
TEST(Drift, AReferenceTheGpsModelCannotExplainIsDropped) {
  const DriftFlight f(2);
  const GroundReference ref = f.reference_at_start(100, 0, {0, 6});
  const auto track = estimate_drift(f.refs(), drift_params(), std::span(&ref, 1));
  ASSERT_TRUE(track);
  EXPECT_FALSE(track->referenced);
  ASSERT_EQ(track->references.size(), 1u);
  EXPECT_FALSE(track->references[0].used);
  EXPECT_NE(track->references[0].why.find("launch elsewhere"), std::string::npos) << track->references[0].why;
  EXPECT_NE(track->note.find("no ground reference"), std::string::npos) << track->note;
  for (const auto& e : f.robust_errors(&*track)) EXPECT_LT(e.norm(), 1.0);
}

// A GPS error the ranges cannot see - a constant offset and a slow trend over the whole flight (a
// walk, a bias) - is the slow part of the model: the references at both ends pin it, the estimates
// are not moved by it and the track follows it.
TEST(Drift, ASlowGpsOffsetAndTrendArePinnedByTheReferencesAtBothEnds) {
  for (unsigned seed = 1; seed <= 2; ++seed) {
    DriftFlight f(seed, 0, 0.05);  // no Gauss-Markov part
    const Eigen::Vector2d offset(0.35, -0.25), trend(-0.3, 0.2);  // trend: the change start to end
    const int64_t t_end = f.measured.front().back().stamp_ns;
    auto gps = [&](int64_t t) { return Eigen::Vector2d(offset + trend * (static_cast<double>(t) / t_end)); };
    for (size_t j = 0; j < f.gds.size(); ++j)
      for (Measurement& m : f.measured[j]) {
        m.waypoint_m.head<2>() += gps(m.stamp_ns);
        m.ground_m = ground_distance_m(m.slant_m, m.waypoint_m.z(), f.gds[j].z());
      }
    std::vector<GroundReference> refs(2);
    refs[0] = {"drone1", "before takeoff", {}, 0.01};
    refs[1] = {"drone1", "after landing", {}, 0.01};
    for (int i = 0; i < 50; ++i) {
      refs[0].samples.emplace_back(-i * kStepNs, gps(0));
      refs[1].samples.emplace_back(t_end + i * kStepNs, gps(t_end));
    }
    const auto track = estimate_drift(f.refs(), drift_params(), refs);
    ASSERT_TRUE(track) << seed;
    EXPECT_TRUE(track->referenced);
    for (const auto& e : f.robust_errors(&*track)) EXPECT_LT(e.norm(), 0.05) << seed << " " << track->note;
    const DroneDrift& dd = track->drones.at("drone1");
    for (int64_t t : {int64_t{0}, t_end / 3, t_end / 2, t_end})
      EXPECT_LT((dd.at(t) - gps(t)).norm(), 0.05) << seed << " t " << t;
  }
}

// Each GD's module ranges with its own constant offset (antenna delay): with the prior on, robust
// estimates it per GD and the positions do not carry it.
TEST(Drift, APerGdRangeOffsetIsEstimated) {
  DriftFlight f(3, 0, 0.03);
  const double offsets[] = {0.09, -0.08, 0.06, -0.05, 0.1, -0.1, 0.03, -0.02, 0.07, -0.06};
  f.distort_slants([&](size_t j, double s) { return s + offsets[j % 10]; });
  const auto raw = f.robust_errors(nullptr);
  f.params.range_bias_sigma_m = 0.05;
  const GroundReference ref = f.reference_at_start(50);
  const auto track = estimate_drift(f.refs(), drift_params(), std::span(&ref, 1));
  ASSERT_TRUE(track);
  for (size_t j = 0; j < f.gds.size(); ++j) {
    EXPECT_NEAR(track->gds.at("GD" + std::to_string(j + 1)).range_bias_m, offsets[j % 10], 0.03) << "GD" << j + 1;
    AlgorithmParams p = f.params;
    p.gd_height_m = f.gds[j].z();
    const Result r = robust(f.measured[j], p);
    ASSERT_TRUE(localized(r));
    EXPECT_NEAR(std::get<Estimate>(r).range_bias_m, offsets[j % 10], 0.03) << "GD" << j + 1;
  }
  EXPECT_LT(rms(f.robust_errors(&*track)), 0.5 * rms(raw)) << rms(raw);
}

// Every range 0.4 % long (the tag's clock): robust's region carries a scale error of
// range_scale_sigma along the direction it moves each estimate, so the regions hold.
TEST(Drift, RobustsRegionCarriesARangeScale) {
  DriftFlight f(4, 0, 0.03);
  f.distort_slants([](size_t, double s) { return s * 1.004; });
  // GDs localized, and how many of them hold their error in their 95 % region.
  auto inside = [&](double scale_sigma) {
    std::pair<int, int> n{0, 0};
    for (size_t j = 0; j < f.gds.size(); ++j) {
      AlgorithmParams p = f.params;
      p.gd_height_m = f.gds[j].z();
      p.gamma_d_m = 0.05;  // a near-perfect GPS: the scale is the error
      p.range_scale_sigma = scale_sigma;
      const Result r = robust(f.measured[j], p);
      if (!localized(r)) continue;
      ++n.first;
      const Estimate& e = std::get<Estimate>(r);
      const Eigen::Vector2d d = e.xy_m - f.gds[j].head<2>();
      n.second += d.transpose() * e.cov_m2.inverse() * d <= 5.991 ? 1 : 0;
    }
    return n;
  };
  const auto without = inside(0), with = inside(0.005);
  EXPECT_GE(with.first, 8);
  EXPECT_EQ(with.first, without.first);
  EXPECT_LT(without.second, without.first - 2);
  EXPECT_EQ(with.second, with.first);
}

// The same scale through the joint fit: the drift absorbs part of it and moves every GD together;
// the joint common uncertainty carries that motion (range_scale_sigma), so robust's regions hold.
TEST(Drift, TheJointRegionCarriesARangeScale) {
  DriftFlight f(4, 0, 0.03);
  f.distort_slants([](size_t, double s) { return s * 1.006; });
  GroundReference refs[2] = {f.reference_at_start(50), f.reference_at_start(50)};
  refs[1].phase = "after landing";
  for (auto& [t, xy] : refs[1].samples) t += f.measured.front().back().stamp_ns + 60 * kStepNs;
  auto inside = [&](double scale_sigma) {
    f.params.range_scale_sigma = scale_sigma;
    const auto track = estimate_drift(f.refs(), drift_params(), refs);
    EXPECT_TRUE(track);
    int n = 0;
    for (size_t j = 0; track && j < f.gds.size(); ++j) {
      AlgorithmParams p = f.params;
      p.gd_height_m = f.gds[j].z();
      std::vector<Measurement> ms = f.measured[j];
      for (auto& m : ms) m = track->corrected(m, p.gd_height_m);
      const GdDrift& g = track->gds.at(ms.front().gd_id);
      p.drift_corrected = true;
      p.drift_sigma_xy_m = track->sigma_lin_m;
      p.drift_cov_m2 = g.common_cov_m2;
      const Result r = robust(ms, p);
      if (!localized(r)) continue;
      const Estimate& e = std::get<Estimate>(r);
      const Eigen::Vector2d d = e.xy_m - f.gds[j].head<2>();
      n += d.transpose() * e.cov_m2.inverse() * d <= 5.991 ? 1 : 0;
    }
    return n;
  };
  const int without = inside(0), with = inside(0.005);
  EXPECT_LT(without, 8);
  EXPECT_GE(with, 9);
}

// --- the localizer: takeoff fixes from the poses, shards ---

class LocalizerDrift : public ::testing::Test {
 protected:
  LocalizerDrift() {
    params.algorithms = {"robust"};
    params.algorithm = flight.params;
    params.drift = drift_params();
    params.provisional_period_s = 1000;
  }
  // Ground poses at HOME (+ drift) for 2 s, then the flight; ranges replayed from the measurements.
  void feed(Localizer& loc, FakeClock& clock) {
    const Eigen::Vector2d d0 = flight.drift.front();
    for (int i = -20; i <= 0; ++i) {
      clock.set(kT0 + i * kStepNs);
      loc.add_pose("drone1", Pose{kT0 + i * kStepNs, Eigen::Vector3d(d0.x(), d0.y(), 0.05), true});
    }
    const auto path = testing::scan_waypoints();
    for (size_t i = 1; i < path.size(); ++i) {
      const int64_t t = kT0 + static_cast<int64_t>(i) * kStepNs;
      Eigen::Vector3d reported = path[i];
      reported.head<2>() += flight.drift[i];
      clock.set(t);
      loc.add_pose("drone1", Pose{t, reported, true});
    }
    for (const auto& ms : flight.measured)
      for (const auto& m : ms)
        if (m.stamp_ns > 0) loc.add_range(Range{"drone1", m.gd_id, kT0 + m.stamp_ns, m.slant_m, 100});
  }
  std::map<std::string, Eigen::Vector2d> finals(Localizer& loc, FakeClock& clock) {
    loc.set_mission_done(true);
    std::map<std::string, Eigen::Vector2d> out;
    for (int i = 0; i < 50 && !loc.finalized(); ++i) {
      clock.advance(std::chrono::milliseconds(100));
      for (const auto& u : loc.poll())
        if (u.status == Status::kFinal) out[u.gd_id] = std::get<Estimate>(u.result).xy_m;
    }
    return out;
  }
  static constexpr int64_t kT0 = 1'700'000'000'000'000'000;
  DriftFlight flight{2};
  LocalizerParams params;
  std::vector<GroundDeviceInfo> infos(bool all_owned) const {
    std::vector<GroundDeviceInfo> v;
    for (size_t j = 0; j < flight.gds.size(); ++j)
      v.push_back({"GD" + std::to_string(j + 1), flight.gds[j].z(), all_owned || j % 2 == 0});
    return v;
  }
};

TEST_F(LocalizerDrift, TheGroundPosesBeforeTakeoffAndAfterLandingAreTheReferences) {
  FakeClock clock{kT0};
  Localizer loc(infos(true), params, clock);
  feed(loc, clock);
  // Back on the ground after the flight 7 m from HOME: a landing elsewhere, not a reference.
  for (int i = 0; i < 5; ++i)
    loc.add_pose("drone1", Pose{kT0 + (100'000 + i) * kStepNs, Eigen::Vector3d(5, 5, 0), true});
  const auto refs = loc.ground_references();
  ASSERT_EQ(refs.size(), 2u);
  EXPECT_EQ(refs[0].phase, "before takeoff");
  ASSERT_EQ(refs[0].samples.size(), 21u);
  EXPECT_EQ(refs[0].samples.back().first, kT0);
  EXPECT_LT((refs[0].samples.back().second - flight.drift.front()).norm(), 1e-9);
  EXPECT_EQ(refs[1].phase, "after landing");
  EXPECT_EQ(refs[1].samples.size(), 5u);
  const auto est = finals(loc, clock);
  ASSERT_EQ(est.size(), flight.gds.size());
  ASSERT_TRUE(loc.drift());
  EXPECT_EQ(loc.drift()->fixes, 21u);
  ASSERT_EQ(loc.drift()->references.size(), 2u);
  EXPECT_TRUE(loc.drift()->references[0].used);
  EXPECT_FALSE(loc.drift()->references[1].used);
  EXPECT_NE(loc.drift()->references[1].why.find("landing elsewhere"), std::string::npos)
      << loc.drift()->references[1].why;
  for (size_t j = 0; j < flight.gds.size(); ++j)
    EXPECT_LT((est.at("GD" + std::to_string(j + 1)) - flight.gds[j].head<2>()).norm(), 0.25) << j;

  // A surveyed take-off point elsewhere: the references are measured from it.
  params.takeoff_point_m = {3, -4};
  FakeClock clock3{kT0};
  Localizer moved(infos(true), params, clock3);
  feed(moved, clock3);
  ASSERT_EQ(moved.ground_references().size(), 1u);
  EXPECT_LT((moved.ground_references()[0].samples.back().second - (flight.drift.front() - Eigen::Vector2d(3, -4))).norm(), 1e-9);

  params.takeoff_at_home = false;
  FakeClock clock2{kT0};
  Localizer no_fix(infos(true), params, clock2);
  feed(no_fix, clock2);
  EXPECT_TRUE(no_fix.ground_references().empty());
}

// After the finals, late data (a range of the flight that arrives after them, the landed drone's
// last poses) refits the finals' GPS model instead of searching it again (tens of fits, while a
// shutdown may be waiting).
TEST_F(LocalizerDrift, LateDataAfterTheFinalsRefitsTheFinalsModel) {
  FakeClock clock{kT0};
  Localizer loc(infos(true), params, clock);
  feed(loc, clock);
  ASSERT_EQ(finals(loc, clock).size(), flight.gds.size());
  ASSERT_TRUE(loc.drift());
  EXPECT_GT(loc.drift()->models_tried, 1);
  const GpsModel model = loc.drift()->model;
  const Measurement& late = flight.measured[0][flight.measured[0].size() / 2];
  loc.add_range(Range{"drone1", late.gd_id, kT0 + late.stamp_ns + 1, late.slant_m, 100});
  clock.advance(std::chrono::seconds(1001));  // one provisional period (1000 s here)
  const auto updates = loc.poll();
  EXPECT_FALSE(updates.empty());
  for (const auto& u : updates) EXPECT_EQ(u.status, Status::kFinal) << u.gd_id;
  ASSERT_TRUE(loc.drift());
  EXPECT_EQ(loc.drift()->models_tried, 1);
  EXPECT_EQ(loc.drift()->model.drift_sigma_m, model.drift_sigma_m);
  EXPECT_EQ(loc.drift()->model.correlation_s, model.correlation_s);
  EXPECT_EQ(loc.drift()->model.white_sigma_m, model.white_sigma_m);
  EXPECT_EQ(loc.drift()->model.slow_sigma_m, model.slow_sigma_m);
}

// A GPS step the table does not know (a satellite change of 1 m halfway): lsq's estimate is what
// it is, but its region widens by the GPS error the joint drift fit saw over each GD's measurements
// and holds where gamma_d's alone does not.
TEST_F(LocalizerDrift, LsqsRegionCarriesTheGpsErrorTheJointFitSaw) {
  flight = DriftFlight(4, 0.3);  // a mild Gauss-Markov drift
  const size_t half = flight.drift.size() / 2;
  const Eigen::Vector2d step(1.1, -0.5);
  for (size_t i = half; i < flight.drift.size(); ++i) flight.drift[i] += step;
  for (size_t j = 0; j < flight.gds.size(); ++j)
    for (Measurement& m : flight.measured[j])
      if (m.stamp_ns >= static_cast<int64_t>(half) * kStepNs) {
        m.waypoint_m.head<2>() += step;
        m.ground_m = ground_distance_m(m.slant_m, m.waypoint_m.z(), flight.gds[j].z());
      }
  params.algorithms = {"robust", "lsq"};
  auto inside = [&](bool drift) {
    LocalizerParams p = params;
    if (!drift) p.drift.correlation_s = 0;
    FakeClock clock{kT0};
    Localizer loc(infos(true), p, clock);
    feed(loc, clock);
    loc.set_mission_done(true);
    int in = 0, n = 0;
    for (int i = 0; i < 50 && !loc.finalized(); ++i) {
      clock.advance(std::chrono::milliseconds(100));
      for (const auto& u : loc.poll()) {
        if (u.status != Status::kFinal || u.algorithm != "lsq") continue;
        const auto& e = std::get<Estimate>(u.result);
        const size_t j = static_cast<size_t>(std::stoi(u.gd_id.substr(2)) - 1);
        const Eigen::Vector2d err = e.xy_m - flight.gds[j].head<2>();
        in += err.transpose() * e.cov_m2.inverse() * err <= 5.991 ? 1 : 0;
        ++n;
      }
    }
    EXPECT_EQ(n, static_cast<int>(flight.gds.size()));
    return in;
  };
  const int with_track = inside(true), table_only = inside(false);
  EXPECT_LE(table_only, 8) << "the step must take the GDs seen after it out of gamma_d's region";
  EXPECT_EQ(with_track, 10) << "table only: " << table_only;
}

// A shard publishes its own GDs only, but corrects with the drift of all of them: its estimates
// equal the single localizer's.
TEST_F(LocalizerDrift, AShardPublishesItsGdsWithTheDriftOfAll) {
  FakeClock c1{kT0}, c2{kT0};
  Localizer whole(infos(true), params, c1);
  Localizer shard(infos(false), params, c2);
  feed(whole, c1);
  feed(shard, c2);
  const auto all = finals(whole, c1);
  const auto mine = finals(shard, c2);
  EXPECT_EQ(mine.size(), (flight.gds.size() + 1) / 2);
  for (const auto& [id, xy] : mine) {
    ASSERT_TRUE(all.count(id)) << id;
    EXPECT_EQ(xy, all.at(id)) << id;
  }
  EXPECT_EQ(shard.drift()->gds.size(), flight.gds.size());
}

// --- the NLoS expectation ---

TEST(RangeError, FollowsThePapersLosTableAndTheNlosRange) {
  AlgorithmParams p;
  p.gd_height_m = 1;
  // 30 m away, 5 m above the GD: 9.5 deg, where the sub-urban P(LoS) is about one half.
  Measurement m = testing::measurement_of({30, 0, 6}, {0, 0, 1}, std::hypot(30.0, 5.0));
  EXPECT_EQ(range_error(m, p).bias_m, 0);  // OPEN (the default): no NLoS
  p.environment = Environment::kSuburban;
  p.nlos_bias_m = 0.3;
  const double elevation = std::atan2(5.0, m.ground_m) * 180 / M_PI;
  const double q = 1 - los_probability(elevation, Environment::kSuburban);
  ASSERT_GT(q, 0.3);
  const RangeError e = range_error(m, p);
  EXPECT_NEAR(e.nlos_probability, q, 1e-12);
  EXPECT_NEAR(e.bias_m, q * 0.3, 1e-12);
  EXPECT_NEAR(e.variance_m2, q * 0.09 * (2 - q), 1e-12);
  // Steep: LoS in the sub-urban table (>= 20 deg).
  Measurement steep = testing::measurement_of({10, 0, 11}, {0, 0, 1}, std::hypot(10.0, 10.0));
  EXPECT_EQ(range_error(steep, p).bias_m, 0);
  // Far beyond the NLoS range (35 m): an NLoS range that long is (almost) impossible.
  Measurement far = testing::measurement_of({50, 0, 11}, {0, 0, 1}, std::hypot(50.0, 10.0));
  EXPECT_LT(range_error(far, p).nlos_probability, 1e-10);
  // robust's sigma carries the mixture's variance.
  EXPECT_GT(measurement_sigma_m(m, p), measurement_sigma_m(steep, p));
}

}  // namespace
}  // namespace uavloc::localization
