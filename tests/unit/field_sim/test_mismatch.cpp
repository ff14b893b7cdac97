// The mismatch suite's error classes (issue 12): the existing modes' draws unchanged (values
// recorded from the code before the suite existed), GPS random walk + bias, steps, mixture, per-GD
// anchor offsets, range scale, launch point, ground dwell, the autopilot's HOME, the config mapping.
#include <gtest/gtest.h>
#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "flight_fixture.hpp"
#include "uavloc/sim/flight.hpp"
#include "uavloc/sim/sim_config.hpp"

namespace uavloc::sim {
namespace {

using testing::paper_gds;

std::vector<FlightEvent> run(const SimSettings& s, uint64_t seed, std::vector<FlightGd> gds = paper_gds(),
                             unsigned drone_index = 0) {
  Flight f(s, MissionPath(s.path), std::move(gds), seed, drone_index);
  std::vector<FlightEvent> out;
  while (auto e = f.next()) out.push_back(std::move(*e));
  return out;
}

std::vector<const FlightEvent*> poses(const std::vector<FlightEvent>& ev) {
  std::vector<const FlightEvent*> p;
  for (const auto& e : ev)
    if (e.kind == FlightEvent::Kind::kPose) p.push_back(&e);
  return p;
}

// Exact ranges (no noise, always LoS) so the systematic parts can be read off.
SimSettings exact() {
  SimSettings s;
  s.errors.mode = NoiseMode::kNone;
  s.link.environment = Environment::kOpen;
  sync_link(s);
  return s;
}

// ---- the existing modes draw exactly what they drew before the suite (values recorded from the
// code at 3fd0820, before any mismatch source existed; a tolerance only for another libm) ----

TEST(MismatchDefaults, PositionErrorsPaperAndWhiteDrawsUnchanged) {
  struct Rec {
    NoiseMode mode;
    int i;
    double x, y, z;
  };
  const Rec rec[] = {{NoiseMode::kPaper, 0, 0.0039014081966615398, -0.10141006625898427, 0.16093787421651715},
                     {NoiseMode::kPaper, 999, -0.1318060809355604, 0.30933931169036238, 0.0062395849902491382},
                     {NoiseMode::kWhite, 0, 0.14737249090185248, -0.2187227406446958, 0.0066419216028916995},
                     {NoiseMode::kWhite, 999, -0.090841122147242381, 0.23807294404852986, 0.079755059334689168}};
  for (NoiseMode mode : {NoiseMode::kPaper, NoiseMode::kWhite}) {
    ErrorParams p;
    p.mode = mode;
    PositionErrors e(p, 42);
    for (int i = 0; i < 1000; ++i) {
      const Eigen::Vector3d v = e.step(0.1);
      for (const auto& r : rec) {
        if (r.mode != mode || r.i != i) continue;
        EXPECT_NEAR(v.x(), r.x, 1e-12) << to_string(mode) << " " << i;
        EXPECT_NEAR(v.y(), r.y, 1e-12) << to_string(mode) << " " << i;
        EXPECT_NEAR(v.z(), r.z, 1e-12) << to_string(mode) << " " << i;
      }
    }
  }
}

TEST(MismatchDefaults, FlightPaperWhiteNoneStreamsUnchanged) {
  // Urban (NLoS draws included), seed 1, the paper's GDs, default settings otherwise.
  struct Rec {
    NoiseMode mode;
    size_t events;
    uint64_t ranges, nlos;
    double sum_e, sum_r;
    double e500_x, e500_y, e500_z;
  };
  const Rec rec[] = {
      {NoiseMode::kPaper, 2978, 5319, 348, 1039.4873356505382, 197212.26634638311, -0.054998793013184777,
       0.43686793475452079, -0.041774040398196516},
      {NoiseMode::kWhite, 2978, 5339, 366, 47.740171092774034, 198115.24383665284, -0.54596794894821887,
       -0.088312009857571164, -0.17171880279967899},
      {NoiseMode::kNone, 2979, 5375, 380, 0, 199561.0299588466, 0, 0, 0}};
  for (const auto& r : rec) {
    SimSettings s;
    s.errors.mode = r.mode;
    s.link.environment = Environment::kUrban;
    sync_link(s);
    Flight f(s, MissionPath(s.path), paper_gds(), 1);
    size_t events = 0, k = 0;
    double sum_e = 0, sum_r = 0;
    while (auto e = f.next()) {
      ++events;
      if (e->kind == FlightEvent::Kind::kPose) {
        if (k == 500) {
          EXPECT_NEAR(e->error.x(), r.e500_x, 1e-12) << to_string(r.mode);
          EXPECT_NEAR(e->error.y(), r.e500_y, 1e-12) << to_string(r.mode);
          EXPECT_NEAR(e->error.z(), r.e500_z, 1e-12) << to_string(r.mode);
        }
        ++k;
        sum_e += e->error.x() + e->error.y() + e->error.z();
      } else {
        for (const auto& x : e->ranges) sum_r += x.distance_m;
      }
    }
    EXPECT_EQ(events, r.events) << to_string(r.mode);
    EXPECT_EQ(f.stats().ranges, r.ranges) << to_string(r.mode);
    EXPECT_EQ(f.stats().nlos, r.nlos) << to_string(r.mode);
    EXPECT_NEAR(sum_e, r.sum_e, 1e-9) << to_string(r.mode);
    EXPECT_NEAR(sum_r, r.sum_r, 1e-6) << to_string(r.mode);
  }
}

// ---- UWB: per-GD anchor offsets and the range scale ----

TEST(AnchorBias, WithinBoundsConstantPerGdAndTheSameForEveryDroneAndOrder) {
  SimSettings s = exact();
  s.link.anchor_bias_m = 0.10;
  const auto gds = paper_gds();
  Flight f(s, MissionPath(s.path), gds, 3);
  std::map<uint16_t, double> offset;
  std::set<double> distinct;
  for (size_t i = 0; i < gds.size(); ++i) {
    const double o = f.anchor_offset_m(i);
    EXPECT_LE(std::abs(o), 0.10);
    offset[gds[i].address] = o;
    distinct.insert(o);
  }
  EXPECT_EQ(distinct.size(), gds.size());  // drawn per GD
  EXPECT_GT(*distinct.rbegin() - *distinct.begin(), 0.05);  // spread over the interval
  // Every range of a GD carries exactly its offset (no noise here).
  size_t n = 0;
  while (auto e = f.next()) {
    if (e->kind != FlightEvent::Kind::kUwbLine) continue;
    const Eigen::Vector3d p = f.true_position(e->t_s);
    for (const auto& r : e->ranges) {
      const auto& g = gds[static_cast<size_t>(r.address - 0x1A01)];
      EXPECT_NEAR(r.distance_m - (p - g.pos).norm(), offset[r.address], 1e-9);
      ++n;
    }
  }
  EXPECT_GT(n, 1000u);
  // The same offsets for another drone of the mission and for the GDs listed in another order;
  // others for another seed.
  auto reversed = gds;
  std::reverse(reversed.begin(), reversed.end());
  const Flight f2(s, MissionPath(s.path), reversed, 3, 1);
  for (size_t i = 0; i < reversed.size(); ++i) EXPECT_EQ(f2.anchor_offset_m(i), offset[reversed[i].address]);
  const Flight f3(s, MissionPath(s.path), gds, 4);
  EXPECT_NE(f3.anchor_offset_m(0), offset[gds[0].address]);
}

TEST(AnchorBias, AddsToThePaperModelWithoutChangingItsDraws) {
  SimSettings s;
  s.link.environment = Environment::kUrban;
  const auto a = run(s, 5);
  s.link.anchor_bias_m = 0.2;
  const auto gds = paper_gds();
  Flight f(s, MissionPath(s.path), gds, 5);
  std::vector<FlightEvent> b;
  while (auto e = f.next()) b.push_back(std::move(*e));
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].kind, b[i].kind);
    EXPECT_EQ(a[i].error, b[i].error);  // GPS / baro untouched
    ASSERT_EQ(a[i].ranges.size(), b[i].ranges.size());
    for (size_t k = 0; k < a[i].ranges.size(); ++k) {
      const size_t g = static_cast<size_t>(a[i].ranges[k].address - 0x1A01);
      EXPECT_NEAR(b[i].ranges[k].distance_m - a[i].ranges[k].distance_m, f.anchor_offset_m(g), 1e-9);
    }
  }
}

TEST(RangeScale, ProportionalToTheTrueSlant) {
  SimSettings s = exact();
  s.link.range_scale = 0.005;
  const auto gds = paper_gds();
  Flight f(s, MissionPath(s.path), gds, 2);
  size_t n = 0;
  while (auto e = f.next()) {
    if (e->kind != FlightEvent::Kind::kUwbLine) continue;
    const Eigen::Vector3d p = f.true_position(e->t_s);
    for (const auto& r : e->ranges) {
      const double truth = (p - gds[static_cast<size_t>(r.address - 0x1A01)].pos).norm();
      EXPECT_NEAR(r.distance_m, truth * 1.005, 1e-9);
      ++n;
    }
  }
  EXPECT_GT(n, 1000u);
  // With the paper's noise: the same draws, shifted by true * scale.
  RangeModelParams p;
  RangeModelParams q = p;
  q.range_scale = 0.005;
  const RangeModel m0(p), m1(q);
  Rng r0 = make_stream(1, kStreamUwb), r1 = make_stream(1, kStreamUwb);
  for (int i = 0; i < 1000; ++i) {
    const double slant = 10 + 0.04 * i;
    const auto d0 = m0.measure(slant, 30, r0), d1 = m1.measure(slant, 30, r1);
    ASSERT_EQ(d0.has_value(), d1.has_value());
    if (!d0) continue;
    EXPECT_NEAR(d1->slant_m - d0->slant_m, slant * 0.005, 1e-9);
    EXPECT_NEAR(d1->systematic_m, slant * 0.005, 1e-12);
  }
}

// ---- GPS: random walk + bias, steps, mixture ----

TEST(GpsRandomWalk, ConstantBiasOfTheGivenSizeAndWalkGrowingAsSqrtT) {
  ErrorParams p;
  p.mode = NoiseMode::kRandomWalk;
  p.gps_walk_m_per_sqrt_s = 0.02;
  p.gps_bias_m = 0.4;
  constexpr int kSeeds = 600;
  double var100 = 0, var400 = 0;
  std::set<double> angles;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    PositionErrors e(p, static_cast<uint64_t>(seed));
    EXPECT_NEAR(e.bias().norm(), 0.4, 1e-12);
    angles.insert(std::atan2(e.bias().y(), e.bias().x()));
    const Eigen::Vector3d first = e.step(0);  // the walk starts at 0: the bias alone
    EXPECT_NEAR((first.head<2>() - e.bias()).norm(), 0, 1e-15);
    for (int i = 1; i <= 4000; ++i) {
      const Eigen::Vector2d w = e.step(0.1).head<2>() - e.bias();
      if (i == 1000) var100 += w.squaredNorm() / 2;
      if (i == 4000) var400 += w.squaredNorm() / 2;
    }
  }
  var100 /= kSeeds;
  var400 /= kSeeds;
  // Per-axis variance q^2 t (1200 axis samples: ~4 % standard error each).
  EXPECT_NEAR(var100, 0.02 * 0.02 * 100, 0.15 * 0.02 * 0.02 * 100);
  EXPECT_NEAR(var400, 0.02 * 0.02 * 400, 0.15 * 0.02 * 0.02 * 400);
  EXPECT_NEAR(var400 / var100, 4.0, 0.8);
  EXPECT_EQ(angles.size(), static_cast<size_t>(kSeeds));  // a seeded direction each
}

TEST(GpsRandomWalk, DefaultsFromGammaD) {
  ErrorParams p;
  p.mode = NoiseMode::kRandomWalk;
  p.gamma_d_m = 0.8;
  EXPECT_NEAR(p.eff_gps_bias_m(), 0.4, 1e-12);
  // The walk's 95 % horizontal radius reaches gamma_d at kWalkHorizonS.
  const double q = p.eff_walk_m_per_sqrt_s();
  EXPECT_NEAR(q * std::sqrt(kWalkHorizonS) * std::sqrt(-2 * std::log(0.05)), 0.8, 1e-12);
  int within = 0;
  constexpr int kSeeds = 1000;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    PositionErrors e(p, static_cast<uint64_t>(seed));
    Eigen::Vector3d v = e.step(0);
    for (int i = 0; i < 600; ++i) v = e.step(1.0);
    within += (v.head<2>() - e.bias()).norm() <= 0.8;
  }
  EXPECT_NEAR(static_cast<double>(within) / kSeeds, 0.95, 0.03);
  p.gps = false;
  EXPECT_EQ(p.eff_walk_m_per_sqrt_s(), 0);
  EXPECT_EQ(p.eff_gps_bias_m(), 0);
  PositionErrors off(p, 1);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(off.step(1.0).head<2>(), Eigen::Vector2d::Zero());
}

TEST(GpsSteps, ThePaperDriftPlusTheGivenNumberOfJumpsInFlight) {
  SimSettings s;
  s.ground_dwell_s = 10;
  const auto paper = run(s, 11);
  s.errors.mode = NoiseMode::kSteps;
  s.errors.gps_steps = 3;
  s.errors.gps_step_m = 1.0;
  Flight f(s, MissionPath(s.path), paper_gds(), 11);
  ASSERT_EQ(f.errors().steps().size(), 3u);
  std::vector<FlightEvent> steps;
  while (auto e = f.next()) steps.push_back(std::move(*e));
  const auto pp = poses(paper), ps = poses(steps);
  ASSERT_EQ(pp.size(), ps.size());
  Eigen::Vector2d prev = Eigen::Vector2d::Zero();
  std::vector<double> jump_t;
  for (size_t i = 0; i < pp.size(); ++i) {
    EXPECT_EQ(pp[i]->error.z(), ps[i]->error.z());  // altitude: the paper's
    const Eigen::Vector2d d = ps[i]->error.head<2>() - pp[i]->error.head<2>();
    if ((d - prev).norm() > 1e-9) {
      EXPECT_LE((d - prev).norm(), 1.0 + 1e-9);
      jump_t.push_back(ps[i]->t_s);
    }
    prev = d;
  }
  ASSERT_EQ(jump_t.size(), 3u);  // distinct instants (a tie would merge two: not for this seed)
  for (double t : jump_t) {
    EXPECT_GE(t, f.takeoff_s());
    EXPECT_LE(t, f.touchdown_s() + 0.1);
  }
  // Sizes uniform in [0, gps_step_m] over many draws.
  ErrorParams p;
  p.mode = NoiseMode::kSteps;
  p.gps_steps = 1;
  p.gps_step_m = 2.0;
  double sum = 0, mx = 0;
  for (int seed = 1; seed <= 500; ++seed) {
    PositionErrors e(p, static_cast<uint64_t>(seed));
    e.schedule_steps(5, 100);
    ASSERT_EQ(e.steps().size(), 1u);
    EXPECT_GE(e.steps()[0].t_s, 5);
    EXPECT_LE(e.steps()[0].t_s, 100);
    sum += e.steps()[0].d_m.norm();
    mx = std::max(mx, e.steps()[0].d_m.norm());
  }
  EXPECT_LE(mx, 2.0);
  EXPECT_NEAR(sum / 500, 1.0, 0.1);
  // No jumps: PAPER exactly.
  s.errors.gps_steps = 0;
  const auto no_steps = run(s, 11);
  const auto none = poses(no_steps);
  for (size_t i = 0; i < pp.size(); ++i) EXPECT_EQ(none[i]->error, pp[i]->error);
}

TEST(GpsMixture, WhiteShareOfTheVarianceAndTheSameTotalLevel) {
  ErrorParams paper;
  ErrorParams mix = paper;
  mix.mode = NoiseMode::kMixture;
  mix.gps_white_fraction = 0.3;
  const double sigma = sigma_2d_95(paper.gamma_d_m);
  PositionErrors a(paper, 21), b(mix, 21);
  std::vector<double> white;
  double sq_total = 0;
  int n_total = 0, within = 0, n_within = 0;
  for (int i = 0; i < 1'000'000; ++i) {
    const Eigen::Vector3d va = a.step(0.1), vb = b.step(0.1);
    EXPECT_EQ(va.z(), vb.z());
    // The Gauss-Markov part is PAPER's scaled by sqrt(1 - f): what is left is the white part.
    if (i < 200000) white.push_back(vb.x() - std::sqrt(0.7) * va.x());
    sq_total += vb.x() * vb.x() + vb.y() * vb.y();
    n_total += 2;
    if (i % 600 == 0) {
      ++n_within;
      within += vb.head<2>().norm() <= paper.gamma_d_m;
    }
  }
  double sw = 0, c1 = 0;
  for (size_t i = 0; i < white.size(); ++i) {
    sw += white[i] * white[i];
    if (i + 1 < white.size()) c1 += white[i] * white[i + 1];
  }
  EXPECT_NEAR(sw / static_cast<double>(white.size()), 0.3 * sigma * sigma, 0.02 * 0.3 * sigma * sigma);
  EXPECT_NEAR(c1 / sw, 0, 0.01);  // uncorrelated
  EXPECT_NEAR(sq_total / n_total, sigma * sigma, 0.1 * sigma * sigma);
  EXPECT_NEAR(static_cast<double>(within) / n_within, 0.95, 4 * std::sqrt(0.95 * 0.05 / n_within));
  // No white share: PAPER exactly.
  mix.gps_white_fraction = 0;
  PositionErrors c(paper, 22), d(mix, 22);
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(c.step(0.1), d.step(0.1));
}

// ---- launch point, ground dwell, the autopilot's HOME ----

TEST(Launch, TakesOffFromAndLandsAtTheLaunchPoint) {
  SimSettings s;
  s.path.home_xy = Eigen::Vector2d(-3, 6);
  const auto ev = run(s, 1);
  const auto p = poses(ev);
  ASSERT_GT(p.size(), 10u);
  EXPECT_EQ(p.front()->truth, Eigen::Vector3d(-3, 6, 0));
  EXPECT_EQ(p.back()->truth, Eigen::Vector3d(-3, 6, 0));
  EXPECT_EQ(launch_point(s), Eigen::Vector3d(-3, 6, 0));
  // The climb is vertical above the launch point.
  EXPECT_NEAR(p[5]->truth.head<2>().x(), -3, 1e-12);
  EXPECT_NEAR(p[5]->truth.head<2>().y(), 6, 1e-12);
  EXPECT_GT(p[5]->truth.z(), 0);
}

TEST(Launch, GroundDwellBeforeTakeoffAndAfterLandingWithGpsError) {
  SimSettings s;
  s.path.home_xy = Eigen::Vector2d(0, 6);
  const double no_dwell = Flight(s, MissionPath(s.path), paper_gds(), 1).duration_s();
  s.ground_dwell_s = 10;
  Flight f(s, MissionPath(s.path), paper_gds(), 1);
  EXPECT_NEAR(f.duration_s(), no_dwell + 20, 1e-9);
  EXPECT_EQ(f.takeoff_s(), 10);
  std::vector<FlightEvent> ev;
  while (auto e = f.next()) ev.push_back(std::move(*e));
  const auto p = poses(ev);
  int before = 0, after = 0;
  std::set<double> errors_on_ground;
  for (const auto* e : p) {
    const bool ground = e->t_s <= 10 || e->t_s >= f.touchdown_s();
    if (ground) {
      EXPECT_EQ(e->truth, Eigen::Vector3d(0, 6, 0)) << e->t_s;
      errors_on_ground.insert(e->error.x());
      before += e->t_s < 10;
      after += e->t_s > f.touchdown_s();
    } else {
      EXPECT_GT(e->truth.z(), 0) << e->t_s;  // airborne in between
    }
  }
  EXPECT_NEAR(before, 100, 1);  // one pose every 0.1 s for 10 s
  EXPECT_NEAR(after, 100, 1);
  EXPECT_GT(errors_on_ground.size(), 150u);  // the GPS error keeps rolling on the ground
  EXPECT_NEAR(p.back()->t_s, f.duration_s(), 1e-9);
  // UWB epochs go on during the dwells.
  bool line_before_takeoff = false;
  for (const auto& e : ev) line_before_takeoff |= e.kind == FlightEvent::Kind::kUwbLine && e.t_s < 10;
  EXPECT_TRUE(line_before_takeoff);
}

TEST(Launch, AutopilotHomeIsTheLaunchPointOnlyWhenAsked) {
  SimSettings s;
  s.path.home_xy = Eigen::Vector2d(0, 6);
  EXPECT_EQ(autopilot_home_enu(s), Eigen::Vector3d::Zero());
  s.autopilot_home_at_launch = true;
  EXPECT_EQ(autopilot_home_enu(s), Eigen::Vector3d(0, 6, 0));
}

// ---- the station config's simulation block ----

TEST(MismatchConfig, FieldsMapToTheSettingsAndDefaultsAreOff) {
  auto cfg = config::load("");
  const SimSettings d = settings_from_config(cfg);
  EXPECT_EQ(d.errors.mode, NoiseMode::kPaper);
  EXPECT_FALSE(d.errors.gps_walk_m_per_sqrt_s.has_value());
  EXPECT_FALSE(d.errors.gps_bias_m.has_value());
  EXPECT_EQ(d.link.anchor_bias_m, 0);
  EXPECT_EQ(d.link.range_scale, 0);
  EXPECT_EQ(d.path.home_xy, Eigen::Vector2d::Zero());
  EXPECT_EQ(d.ground_dwell_s, 0);
  EXPECT_FALSE(d.autopilot_home_at_launch);
  ASSERT_TRUE(google::protobuf::TextFormat::MergeFromString(
      "simulation { noise: RANDOM_WALK gps_walk_m_per_sqrt_s: 0.03 gps_bias_m: 0.2 gps_steps: 4 gps_step_m: 1.5 "
      "gps_white_fraction: 0.25 anchor_bias_m: 0.1 range_scale: 0.005 launch_east_m: -2 launch_north_m: 6 "
      "ground_dwell_s: 10 autopilot_home_at_launch: true }",
      &cfg));
  const SimSettings s = settings_from_config(cfg);
  EXPECT_EQ(s.errors.mode, NoiseMode::kRandomWalk);
  EXPECT_EQ(*s.errors.gps_walk_m_per_sqrt_s, 0.03);
  EXPECT_EQ(*s.errors.gps_bias_m, 0.2);
  EXPECT_EQ(s.errors.gps_steps, 4u);
  EXPECT_EQ(s.errors.gps_step_m, 1.5);
  EXPECT_EQ(s.errors.gps_white_fraction, 0.25);
  EXPECT_EQ(s.link.anchor_bias_m, 0.1);
  EXPECT_EQ(s.link.range_scale, 0.005);
  EXPECT_EQ(s.path.home_xy, Eigen::Vector2d(-2, 6));
  EXPECT_EQ(s.ground_dwell_s, 10);
  EXPECT_TRUE(s.autopilot_home_at_launch);
  EXPECT_FALSE(s.link.white);  // the UWB error stays the paper's truncated Gaussian
  for (const char* mode : {"STEPS", "MIXTURE"}) {
    auto c = cfg;
    ASSERT_TRUE(google::protobuf::TextFormat::MergeFromString(std::string("simulation { noise: ") + mode + " }", &c));
    EXPECT_EQ(settings_from_config(c).errors.mode,
              std::string(mode) == "STEPS" ? NoiseMode::kSteps : NoiseMode::kMixture);
  }
  for (const char* bad : {"simulation { gps_white_fraction: 1.5 }", "simulation { anchor_bias_m: -0.1 }",
                          "simulation { ground_dwell_s: -1 }", "simulation { range_scale: -1 }",
                          "simulation { gps_bias_m: -1 }"}) {
    auto c = config::load("");
    ASSERT_TRUE(google::protobuf::TextFormat::MergeFromString(bad, &c));
    EXPECT_THROW(settings_from_config(c), std::invalid_argument) << bad;
  }
  EXPECT_EQ(parse_noise_mode("random-walk"), NoiseMode::kRandomWalk);
  EXPECT_EQ(parse_noise_mode("steps"), NoiseMode::kSteps);
  EXPECT_EQ(parse_noise_mode("mixture"), NoiseMode::kMixture);
}

}  // namespace
}  // namespace uavloc::sim
