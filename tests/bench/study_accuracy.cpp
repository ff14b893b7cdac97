// study_accuracy: the localization accuracy of every algorithm over many simulated missions, in
// one process and in seconds (a benchmark: prints figures; asserts only what its check options ask).
//
// Each mission is the simulator's own flight (uavloc::sim::Flight: the same path, error sources,
// link model and PANS epochs as uavloc-field-sim for that seed) fed to the localizer's core
// (uavloc::localization::Localizer, with the parameters uavloc-localizer takes from the same
// station config). What it leaves out is the wire: ranges are stamped at their true epoch time and
// poses at their true time, as a gateway with perfect time stamping would. So it measures the
// algorithms, not the gateways; the demo measures both. The one part of the gateway it does model:
// with drone.home_from_autopilot the MAVLink gateway reports poses about the autopilot's HOME, so
// they are shifted by where the simulated autopilot puts HOME (simulation.autopilot_home_at_launch).
//
// usage: study_accuracy [--config FILE] [--set TEXT]... [--seeds A-B] [--h H1,H2,..]
//                       [--noise paper|white|none|random_walk|steps|mixture] [--algorithms a,b,..]
//                       [--per-gd] [--max-robust-over-omni R] [--min-omni-in-bound F]
//                       [--max-rms-over-crb R]
//        study_accuracy --suite mismatch [--quick] [--check] [--scenarios a,b,..] [same options]
// Single mode prints, per h: mean / RMS / p95 ground error of every algorithm over all GDs and
// seeds, the share of GDs within bound_m, the coverage of the 95 % error regions (cov_m2), robust's
// RMSE over its Cramer-Rao bound, and the mean error ratio of each algorithm to omni.
// Suite mode (issue 12) runs a table of scenarios, each a list of --set snippets merged into the
// config, and prints one line per scenario and h (see print_suite_header).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/LU>
#include <google/protobuf/text_format.h>

#include "uavloc/localization/localizer.hpp"
#include "uavloc/localizer_config/params.hpp"
#include "uavloc/runtime/clock.hpp"
#include "uavloc/sim/flight.hpp"
#include "uavloc/sim/sim_config.hpp"

namespace loc = uavloc::localization;
namespace sim = uavloc::sim;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The 2-dof chi-square 95 % quantile: e^T cov^-1 e <= this inside the 95 % error ellipse.
constexpr double kChi2Dof2At95 = 5.991;

struct Options {
  std::string config;  // empty: the embedded paper testbed
  std::vector<std::string> sets;  // text-format snippets merged into the config
  int seed_first = 1, seed_last = 10;
  bool seeds_given = false;
  std::vector<double> heights{10, 20, 30};
  std::string noise;  // empty: the config's
  std::vector<std::string> algorithms;
  bool per_gd = false;
  // Checks (exit 1 when one fails, for ctest): every h's mean error robust / omni at most this,
  // omni within its bound_m for at least this share of GDs, robust's RMSE / its mean CRB at most.
  double max_robust_over_omni = 0, min_omni_in_bound = 0, max_rms_over_crb = 0;
  // Suite mode.
  std::string suite;                   // "mismatch" or empty (single mode)
  bool quick = false;                  // seeds 1-5 unless --seeds
  bool check_targets = false;          // --check: the targets
  std::vector<std::string> scenarios;  // empty: all
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  size_t i = 0;
  while (i <= s.size()) {
    const size_t j = std::min(s.find(',', i), s.size());
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j + 1;
  }
  return out;
}

// ---- the mismatch suite (issue 12) ----

// One scenario: --set snippets merged into the config after the user's own. `correlated`: the
// drone's GPS error is correlated in time (robust's drift correction must then beat omni by 2x).
struct Scenario {
  std::string name;
  bool correlated;
  std::vector<std::string> sets;
  bool field = false;  // the field-scale layout (field_scale) instead of the config's GDs and area
};

// A field rather than the testbed: 9 GDs on a 3 x 3 grid 100 m apart (beyond the radio's LoS range
// of each other, so the drone ranges one or two at a time), a 10 minute scan. Where a GD's window
// is a small part of the flight, the constant part of the GPS error over the whole flight and the
// drift of the take-off and landing moments are different things: the class of failure a
// testbed, where every GD is seen all flight long, cannot show.
void field_scale(uavloc::config::StationConfig& cfg) {
  cfg.clear_gd();
  for (int i = 0; i < 9; ++i) {
    auto* g = cfg.add_gd();
    g->set_id("F" + std::to_string(i + 1));
    g->set_uwb_address(0x1B01 + i);
    g->set_x_m(20 + 100 * (i % 3));
    g->set_y_m(20 + 100 * (i / 3));
  }
  auto* area = cfg.mutable_mission()->mutable_area();
  area->set_x_min_m(-10);
  area->set_x_max_m(250);
  area->set_y_min_m(-10);
  area->set_y_max_m(250);
}

// Every scenario has the drone on the ground for 10 s before takeoff and after landing, so the
// localizer has ground samples at both ends.
const char* const kGroundDwell = "simulation { ground_dwell_s: 10 }";

const std::vector<Scenario>& mismatch_suite() {
  static const std::vector<Scenario> suite = {
      {"paper", true, {}},  // the paper's model (Gauss-Markov GPS, tau 30 s): what robust assumes
      {"gps-white", false, {"simulation { noise: WHITE }"}},
      {"gm-5", true, {"simulation { gps_tau_s: 5 }"}},
      {"gm-120", true, {"simulation { gps_tau_s: 120 }"}},
      {"gm-300", true, {"simulation { gps_tau_s: 300 }"}},
      {"gps-walk", true, {"simulation { noise: RANDOM_WALK }"}},  // walk + bias, defaults from gamma_d
      {"gps-steps", true, {"simulation { noise: STEPS }"}},       // one jump of up to 1 m in flight
      {"gps-mixture", true, {"simulation { noise: MIXTURE }"}},   // half white, half Gauss-Markov
      {"nlos-dense", true, {"simulation { environment: DENSE }"}},  // the localizer expects SUBURBAN
      {"anchor-bias", true, {"simulation { anchor_bias_m: 0.10 }"}},
      {"range-scale", true, {"simulation { range_scale: 0.005 }"}},
      // Launched 6 m north of HOME, the station config has the surveyed take-off point.
      {"launch-away-surveyed", true, {"simulation { launch_north_m: 6 }", "takeoff_point { x_m: 0 y_m: 6 }"}},
      // Launched 6 m north; the autopilot's HOME is the launch point; the station config as shipped
      // (HOME from the config, the localizer assuming takeoff at HOME).
      {"launch-away-autopilot-home", true, {"simulation { launch_north_m: 6 autopilot_home_at_launch: true }"}},
      // The same GPS error classes on a field (field_scale): Gauss-Markov and white.
      {"field", true, {}, true},
      {"field-white", false, {"simulation { noise: WHITE }"}, true},
  };
  return suite;
}

[[noreturn]] void usage(int rc) {
  std::fputs("study_accuracy [--config FILE] [--set TEXT]... [--seeds A-B] [--h H1,H2,..]\n"
             "               [--noise paper|white|none|random_walk|steps|mixture] [--algorithms a,b,..]\n"
             "               [--per-gd] [--max-robust-over-omni R] [--min-omni-in-bound F] [--max-rms-over-crb R]\n"
             "study_accuracy --suite mismatch [--quick] [--check] [--scenarios a,b,..] [the options above]\n"
             "The ground error of every localization algorithm over simulated missions (the\n"
             "simulator's flight fed to the localizer core in-process, ideal time stamps).\n"
             "Defaults: the embedded paper testbed, seeds 1-10, h 10,20,30, the config's noise.\n"
             "--set merges a text-format snippet into the config, e.g.\n"
             "  --set 'localizer { takeoff_at_home: false }'\n"
             "The --max/--min options check every h and exit 1 when one fails.\n"
             "--suite mismatch: issue 12's scenarios (each with 10 s on the ground before takeoff and\n"
             "after landing), seeds 1-20 (--quick: 1-5), algorithms omni,lsq,robust; one line per\n"
             "scenario and h. --check exits 1 when one misses the targets: robust <= 1.1 x lsq;\n"
             "robust <= 0.5 x omni where the GPS error is correlated; robust RMSE <= 1.2 x CRB on\n"
             "gps-white; robust's and lsq's 95 % regions cover >= 93 % of the GDs. Without --check\n"
             "it exits 1 only when a scenario gives no estimate of robust, lsq or omni.\n",
             rc ? stderr : stdout);
  std::exit(rc);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "study_accuracy: %s needs a value\n", a.c_str());
        usage(2);
      }
      return argv[++i];
    };
    if (a == "-h" || a == "--help") usage(0);
    if (a == "--config") {
      o.config = value();
    } else if (a == "--seeds") {
      const std::string v = value();
      if (std::sscanf(v.c_str(), "%d-%d", &o.seed_first, &o.seed_last) != 2 || o.seed_first < 0 ||
          o.seed_last < o.seed_first) {
        std::fprintf(stderr, "study_accuracy: --seeds wants A-B with 0 <= A <= B, got '%s'\n", v.c_str());
        usage(2);
      }
      o.seeds_given = true;
    } else if (a == "--h") {
      o.heights.clear();
      for (const auto& h : split(value())) o.heights.push_back(std::stod(h));
    } else if (a == "--noise") {
      o.noise = value();
    } else if (a == "--algorithms") {
      o.algorithms = split(value());
    } else if (a == "--set") {
      o.sets.push_back(value());
    } else if (a == "--max-robust-over-omni") {
      o.max_robust_over_omni = std::stod(value());
    } else if (a == "--min-omni-in-bound") {
      o.min_omni_in_bound = std::stod(value());
    } else if (a == "--max-rms-over-crb") {
      o.max_rms_over_crb = std::stod(value());
    } else if (a == "--per-gd") {
      o.per_gd = true;
    } else if (a == "--suite") {
      o.suite = value();
      if (o.suite != "mismatch") {
        std::fprintf(stderr, "study_accuracy: --suite '%s': the only suite is 'mismatch'\n", o.suite.c_str());
        usage(2);
      }
    } else if (a == "--quick") {
      o.quick = true;
    } else if (a == "--check") {
      o.check_targets = true;
    } else if (a == "--scenarios") {
      o.scenarios = split(value());
    } else {
      std::fprintf(stderr, "study_accuracy: unknown argument '%s'\n", a.c_str());
      usage(2);
    }
  }
  if (o.suite.empty() && (o.quick || o.check_targets || !o.scenarios.empty())) {
    std::fprintf(stderr, "study_accuracy: --quick, --check and --scenarios need --suite mismatch\n");
    usage(2);
  }
  if (!o.suite.empty() && !o.seeds_given) {
    o.seed_first = 1;
    o.seed_last = o.quick ? 5 : 20;
  }
  return o;
}

// ---- one mission, and the per-algorithm tally shared by both modes ----

struct Sample {
  double err_m = 0;
  bool within_bound = false;
  double crb_m = kNaN;
  double chi2 = kNaN;  // e^T cov^-1 e; NaN without a usable covariance
};

struct Tally {
  std::vector<Sample> samples;
  int failed = 0;
};

using Tallies = std::map<std::string, Tally>;  // by algorithm

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1)];
}

double chi2_of(const Eigen::Vector2d& e, const Eigen::Matrix2d& cov) {
  if (!cov.allFinite() || !(cov.determinant() > 0)) return kNaN;
  return e.dot(cov.inverse() * e);
}

// One simulated mission at altitude h: final estimates of every (GD, algorithm) into `tally`.
void fly_one(const uavloc::config::StationConfig& cfg_in, double h, int seed, const Options& o, Tallies& tally) {
  uavloc::config::StationConfig cfg = cfg_in;
  cfg.mutable_mission()->set_altitude_m(h);
  if (!o.noise.empty()) {
    uavloc::config::Simulation::Noise n;
    std::string upper = o.noise;
    for (auto& c : upper) c = c == '-' ? '_' : static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (!uavloc::config::Simulation::Noise_Parse(upper, &n))
      throw std::invalid_argument("--noise '" + o.noise + "': expected paper, white, none, random_walk, steps or mixture");
    cfg.mutable_simulation()->set_noise(n);
  }
  const sim::SimSettings set = sim::settings_from_config(cfg, h);
  std::vector<sim::FlightGd> gds;
  std::map<uint16_t, std::string> by_address;
  std::map<std::string, Eigen::Vector3d> truth;
  for (const auto& g : cfg.gd()) {
    const Eigen::Vector3d pos(g.x_m(), g.y_m(), uavloc::config::gd_height_m(cfg, g));
    gds.push_back({g.id(), static_cast<uint16_t>(g.uwb_address()), pos});
    by_address[static_cast<uint16_t>(g.uwb_address())] = g.id();
    truth[g.id()] = pos;
  }
  loc::ParamOverrides over;
  over.algorithms = o.algorithms;
  loc::LocalizerParams params = loc::params_from_config(cfg, over);
  params.provisional_period_s = 1e9;  // the finals are what is studied: skip the provisionals
  uavloc::FakeClock clock;
  const int64_t t0 = clock.now_ns();
  loc::Localizer localizer(loc::ground_devices(cfg, [](const std::string&) { return true; }), params,
                           clock);
  localizer.set_rolling_accuracy(set.errors.eff_gamma_d());
  const std::string drone = "drone1";
  // The MAVLink gateway's ENU origin: the autopilot's HOME with drone.home_from_autopilot, else
  // the config's (a flat shift: the frames' rotation over a few metres is far below a millimetre).
  const bool home_from_autopilot = cfg.drone_size() > 0 && cfg.drone(0).home_from_autopilot();
  const Eigen::Vector3d frame_shift = home_from_autopilot ? sim::autopilot_home_enu(set) : Eigen::Vector3d::Zero();
  sim::Flight flight(set, sim::MissionPath(sim::split_area(set.path, 1, 0)), gds, static_cast<uint64_t>(seed), 0);
  const double latency_s = set.pans.uart_latency_ms * 1e-3;
  while (const auto e = flight.next()) {
    clock.set(t0 + uavloc::s_to_ns(e->t_s));
    if (e->kind == sim::FlightEvent::Kind::kPose) {
      loc::Pose p;
      p.stamp_ns = t0 + uavloc::s_to_ns(e->t_s);
      p.enu_m = e->truth + e->error - frame_shift;
      p.usable = !e->mavlink_lost;
      localizer.add_pose(drone, p);
    } else {
      for (const auto& r : e->ranges) {
        loc::Range range;
        range.drone_id = drone;
        range.gd_id = by_address.at(r.address);
        range.stamp_ns = t0 + uavloc::s_to_ns(e->t_s - latency_s);
        range.slant_m = r.distance_m;
        localizer.add_range(range);
      }
    }
    localizer.poll();
  }
  localizer.set_mission_done(true);
  std::vector<loc::EstimateUpdate> finals;
  for (int i = 0; i < 100 && !localizer.finalized(); ++i) {
    clock.advance(std::chrono::milliseconds(100));
    for (auto& u : localizer.poll())
      if (u.status == loc::Status::kFinal || u.status == loc::Status::kFailed) finals.push_back(u);
  }
  for (const auto& u : finals) {
    Tally& t = tally[u.algorithm];
    if (const auto* est = std::get_if<loc::Estimate>(&u.result)) {
      const Eigen::Vector2d ev = est->xy_m - truth.at(u.gd_id).head<2>();
      const double err = ev.norm();
      t.samples.push_back({err, err <= est->bound_m, est->crb_m, chi2_of(ev, est->cov_m2)});
      if (o.per_gd)
        std::printf("  h %4.1f seed %3d %-6s %-8s err %6.3f (%+6.3f %+6.3f) bound %6.3f crb %6.3f\n",
                    h, seed, u.gd_id.c_str(), u.algorithm.c_str(), err, ev.x(), ev.y(), est->bound_m,
                    est->crb_m);
    } else {
      ++t.failed;
    }
  }
}

// Every seed of `o` at h; `progress` is told each seed done.
Tallies run_missions(const uavloc::config::StationConfig& cfg, double h, const Options& o,
                     const std::function<void(int done, int of)>& progress) {
  Tallies tally;
  const int of = o.seed_last - o.seed_first + 1;
  for (int seed = o.seed_first; seed <= o.seed_last; ++seed) {
    fly_one(cfg, h, seed, o, tally);
    progress(seed - o.seed_first + 1, of);
  }
  return tally;
}

// One algorithm's figures over a tally.
struct Summary {
  size_t n = 0;
  int failed = 0;
  double mean = kNaN, rms = kNaN, p95 = kNaN;
  double in_bound = kNaN;  // share within bound_m
  double rms_crb = kNaN;   // RMS of the reported crb_m (NaN: none reported)
  // Share with e^T cov^-1 e <= 5.991 (an estimate without a covariance counts as not covered;
  // NaN when no estimate has one: the algorithm reports no region).
  double coverage = kNaN;
  double rms_over_crb() const { return rms / rms_crb; }
};

Summary summarize(const Tally& t) {
  Summary s;
  s.n = t.samples.size();
  s.failed = t.failed;
  if (s.n == 0) return s;
  std::vector<double> errs;
  double sum = 0, sq = 0, crb_sq = 0;
  int within = 0, crbs = 0, covered = 0, with_cov = 0;
  for (const auto& x : t.samples) {
    errs.push_back(x.err_m);
    sum += x.err_m;
    sq += x.err_m * x.err_m;
    within += x.within_bound ? 1 : 0;
    covered += x.chi2 <= kChi2Dof2At95 ? 1 : 0;  // false for NaN
    with_cov += std::isfinite(x.chi2) ? 1 : 0;
    if (std::isfinite(x.crb_m)) {
      crb_sq += x.crb_m * x.crb_m;
      ++crbs;
    }
  }
  const double n = static_cast<double>(s.n);
  s.mean = sum / n;
  s.rms = std::sqrt(sq / n);
  s.p95 = percentile(errs, 0.95);
  s.in_bound = within / n;
  if (with_cov > 0) s.coverage = covered / n;
  if (crbs > 0) s.rms_crb = std::sqrt(crb_sq / crbs);
  return s;
}

Summary summary_of(const Tallies& tally, const std::string& algorithm) {
  const auto it = tally.find(algorithm);
  return it == tally.end() ? Summary{} : summarize(it->second);
}

// Merges each snippet into cfg; throws naming the bad one.
void merge(uavloc::config::StationConfig& cfg, const std::vector<std::string>& sets) {
  for (const auto& text : sets)
    if (!google::protobuf::TextFormat::MergeFromString(text, &cfg))
      throw std::invalid_argument("--set '" + text + "' is not valid station config text");
}

// ---- single mode ----

int run_single(const uavloc::config::StationConfig& cfg, const Options& o) {
  std::printf("study_accuracy: %s%s, seeds %d-%d, noise %s\n",
              o.config.empty() ? "the embedded paper testbed" : o.config.c_str(),
              o.sets.empty() ? "" : " with --set", o.seed_first, o.seed_last,
              o.noise.empty() ? "from the config" : o.noise.c_str());
  int failures = 0;
  auto check = [&](bool ok, const std::string& what) {
    if (!ok) {
      std::printf("CHECK FAILED: %s\n", what.c_str());
      ++failures;
    }
  };
  for (double h : o.heights) {
    const Tallies tally = run_missions(cfg, h, o, [&](int done, int of) {
      std::fprintf(stderr, "\r  h %.0f m: seed %d/%d", h, done, of);
    });
    std::fprintf(stderr, "\n");
    const double omni_mean = summary_of(tally, "omni").mean;
    std::printf("\nh = %.0f m\n%-8s %7s %7s %7s %7s %7s %8s %8s %7s %8s\n", h, "algo", "n", "failed", "mean", "rms",
                "p95", "in bound", "coverage", "/omni", "rms/crb");
    for (const auto& [name, t] : tally) {
      const Summary s = summarize(t);
      const double ratio = s.mean / omni_mean;
      char h_txt[32];
      std::snprintf(h_txt, sizeof h_txt, "h = %.0f m: ", h);
      if (name == "robust" && o.max_robust_over_omni > 0)
        check(std::isfinite(ratio) && ratio <= o.max_robust_over_omni,
              h_txt + std::string("robust / omni mean error ") + std::to_string(ratio));
      if (name == "robust" && o.max_rms_over_crb > 0)
        check(std::isfinite(s.rms_crb) && s.rms_over_crb() <= o.max_rms_over_crb,
              h_txt + std::string("robust RMSE / CRB ") + std::to_string(s.rms_over_crb()));
      if (name == "omni" && o.min_omni_in_bound > 0)
        check(s.n > 0 && s.in_bound >= o.min_omni_in_bound,
              h_txt + std::string("omni within bound_m ") + std::to_string(s.in_bound));
      if (t.failed > 0 && (name == "robust" || name == "omni"))
        check(false, h_txt + name + " failed for " + std::to_string(t.failed) + " GDs");
      char coverage[16] = "       -";
      if (std::isfinite(s.coverage)) std::snprintf(coverage, sizeof coverage, "%7.1f%%", 100.0 * s.coverage);
      std::printf("%-8s %7zu %7d %7.3f %7.3f %7.3f %7.1f%% %s %7.2f", name.c_str(), s.n, s.failed, s.mean, s.rms,
                  s.p95, 100.0 * s.in_bound, coverage, ratio);
      if (std::isfinite(s.rms_crb)) std::printf(" %8.2f", s.rms_over_crb());
      std::printf("\n");
    }
  }
  if (failures > 0) {
    std::printf("%d check(s) failed\n", failures);
    return 1;
  }
  return 0;
}

// ---- suite mode ----

void print_suite_header(const Options& o) {
  std::printf("study_accuracy --suite %s: %s%s, seeds %d-%d, each scenario with %s\n", o.suite.c_str(),
              o.config.empty() ? "the embedded paper testbed" : o.config.c_str(), o.sets.empty() ? "" : " with --set",
              o.seed_first, o.seed_last, kGroundDwell);
  std::printf("mean ground error (m) of robust, lsq, omni over every GD and seed; ratios of the means; robust's\n"
              "RMSE / the RMS of its reported crb_m; coverage = share of GD estimates inside their 95 %% region\n"
              "(e^T cov^-1 e <= 5.991); corr: GPS error correlated in time (the robust <= 0.5 x omni target);\n"
              "n / fail: robust's estimates / failed GDs\n");
  std::printf("%-27s %4s %4s %5s %4s %7s %7s %7s %8s %7s %8s %7s %7s\n", "scenario", "h", "corr", "n", "fail",
              "robust", "lsq", "omni", "rob/omni", "rob/lsq", "rmse/crb", "cov rob", "cov lsq");
}

int run_suite(const uavloc::config::StationConfig& base, Options o) {
  if (o.algorithms.empty()) o.algorithms = {"omni", "lsq", "robust"};
  std::vector<const Scenario*> chosen;
  for (const auto& name : o.scenarios) {
    const auto& all = mismatch_suite();
    const auto it = std::find_if(all.begin(), all.end(), [&](const Scenario& s) { return s.name == name; });
    if (it == all.end()) {
      std::string known;
      for (const auto& s : all) known += (known.empty() ? "" : ", ") + s.name;
      throw std::invalid_argument("--scenarios: unknown scenario '" + name + "' (known: " + known + ")");
    }
    chosen.push_back(&*it);
  }
  if (chosen.empty())
    for (const auto& s : mismatch_suite()) chosen.push_back(&s);
  print_suite_header(o);
  std::fflush(stdout);
  int failed_checks = 0, checks = 0, no_estimates = 0, lines = 0;
  std::vector<std::string> failed_where;
  for (const Scenario* sc : chosen) {
    auto cfg = base;
    if (sc->field) field_scale(cfg);
    merge(cfg, {kGroundDwell});
    merge(cfg, sc->sets);
    for (double h : o.heights) {
      const Tallies tally = run_missions(cfg, h, o, [&](int done, int of) {
        std::fprintf(stderr, "\r%-27s h %2.0f m: seed %d/%d", sc->name.c_str(), h, done, of);
      });
      std::fprintf(stderr, "\n");
      const Summary r = summary_of(tally, "robust"), l = summary_of(tally, "lsq"), m = summary_of(tally, "omni");
      const double r_over_omni = r.mean / m.mean, r_over_lsq = r.mean / l.mean;
      std::printf("%-27s %4.0f %4s %5zu %4d %7.3f %7.3f %7.3f %8.2f %7.2f %8.2f %6.1f%% %6.1f%%\n", sc->name.c_str(), h,
                  sc->correlated ? "yes" : "no", r.n, r.failed, r.mean, l.mean, m.mean, r_over_omni, r_over_lsq,
                  r.rms_over_crb(), 100 * r.coverage, 100 * l.coverage);
      ++lines;
      char where[96];
      std::snprintf(where, sizeof where, "%s h %.0f", sc->name.c_str(), h);
      if (r.n == 0 || l.n == 0 || m.n == 0) {
        std::printf("NO ESTIMATES: %s: robust %zu, lsq %zu, omni %zu\n", where, r.n, l.n, m.n);
        ++no_estimates;
      }
      if (o.check_targets) {
        bool any = false;
        auto check = [&](bool ok, const char* what, double value, double limit) {
          ++checks;
          if (ok) return;
          std::printf("CHECK FAILED: %s: %s %.3f (target %.3f)\n", where, what, value, limit);
          ++failed_checks;
          any = true;
        };
        check(r_over_lsq <= 1.1, "robust / lsq mean error", r_over_lsq, 1.1);
        if (sc->correlated) check(r_over_omni <= 0.5, "robust / omni mean error", r_over_omni, 0.5);
        if (sc->name == "gps-white" || sc->name == "field-white") check(r.rms_over_crb() <= 1.2, "robust RMSE / CRB", r.rms_over_crb(), 1.2);
        check(r.coverage >= 0.93, "robust 95 % region coverage", r.coverage, 0.93);
        check(l.coverage >= 0.93, "lsq 95 % region coverage", l.coverage, 0.93);
        if (any) failed_where.push_back(where);
      }
      std::fflush(stdout);
    }
  }
  std::printf("%d scenario line(s) over %zu scenario(s)", lines, chosen.size());
  if (o.check_targets) {
    std::printf("; checks: %d of %d failed, %zu of %d scenario x h line(s) missing a target", failed_checks, checks,
                failed_where.size(), lines);
  }
  std::printf("\n");
  if (no_estimates > 0) std::printf("%d line(s) without estimates\n", no_estimates);
  return no_estimates > 0 || failed_checks > 0 ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) try {
  const Options o = parse(argc, argv);
  auto cfg = uavloc::config::load(o.config);
  merge(cfg, o.sets);
  return o.suite.empty() ? run_single(cfg, o) : run_suite(cfg, o);
} catch (const std::exception& e) {
  std::fprintf(stderr, "study_accuracy: %s\n", e.what());
  return 1;
}
