// study_accuracy: the localization accuracy of every algorithm over many simulated missions, in
// one process and in seconds (a benchmark: prints figures, asserts nothing).
//
// Each mission is the simulator's own flight (uavloc::sim::Flight: the same path, error sources,
// link model and PANS epochs as uavloc-field-sim for that seed) fed to the localizer's core
// (uavloc::localization::Localizer, with the parameters uavloc-localizer takes from the same
// station config). What it leaves out is the wire: ranges are stamped at their true epoch time and
// poses at their true time, as a gateway with perfect time stamping would. So it measures the
// algorithms, not the gateways; the demo measures both.
//
// usage: study_accuracy [--config FILE] [--set TEXT]... [--seeds A-B] [--h H1,H2,..]
//                       [--noise paper|white|none] [--algorithms a,b,..] [--per-gd]
//                       [--max-robust-over-omni R] [--min-omni-in-bound F] [--max-rms-over-crb R]
// Prints, per h: mean / RMS / p95 ground error of every algorithm over all GDs and seeds, the
// share of GDs within bound_m, robust's RMSE over its mean Cramer-Rao bound, and the
// mean error ratio of each algorithm to omni.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <google/protobuf/text_format.h>

#include "uavloc/localization/localizer.hpp"
#include "uavloc/localizer_config/params.hpp"
#include "uavloc/runtime/clock.hpp"
#include "uavloc/sim/flight.hpp"
#include "uavloc/sim/sim_config.hpp"

namespace loc = uavloc::localization;
namespace sim = uavloc::sim;

namespace {

struct Options {
  std::string config;  // empty: the embedded paper testbed
  std::vector<std::string> sets;  // text-format snippets merged into the config
  int seed_first = 1, seed_last = 10;
  std::vector<double> heights{10, 20, 30};
  std::string noise;  // empty: the config's
  std::vector<std::string> algorithms;
  bool per_gd = false;
  // Checks (exit 1 when one fails, for ctest): every h's mean error robust / omni at most this,
  // omni within its bound_m for at least this share of GDs, robust's RMSE / its mean CRB at most.
  double max_robust_over_omni = 0, min_omni_in_bound = 0, max_rms_over_crb = 0;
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

[[noreturn]] void usage(int rc) {
  std::fputs("study_accuracy [--config FILE] [--set TEXT]... [--seeds A-B] [--h H1,H2,..]\n"
             "               [--noise paper|white|none] [--algorithms a,b,..] [--per-gd]\n"
             "               [--max-robust-over-omni R] [--min-omni-in-bound F] [--max-rms-over-crb R]\n"
             "The ground error of every localization algorithm over simulated missions (the\n"
             "simulator's flight fed to the localizer core in-process, ideal time stamps).\n"
             "Defaults: the embedded paper testbed, seeds 1-10, h 10,20,30, the config's noise.\n"
             "--set merges a text-format snippet into the config, e.g.\n"
             "  --set 'localizer { takeoff_at_home: false }'\n"
             "The --max/--min options check every h and exit 1 when one fails.\n",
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
    } else {
      std::fprintf(stderr, "study_accuracy: unknown argument '%s'\n", a.c_str());
      usage(2);
    }
  }
  return o;
}

struct Sample {
  double err_m = 0;
  bool within_bound = false;
  double crb_m = std::numeric_limits<double>::quiet_NaN();
};

struct Tally {
  std::vector<Sample> samples;
  int failed = 0;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1)];
}

// One simulated mission at altitude h: final estimates of every (GD, algorithm).
void fly_one(const uavloc::config::StationConfig& cfg_in, double h, int seed, const Options& o,
             std::map<std::string, Tally>& tally) {
  uavloc::config::StationConfig cfg = cfg_in;
  cfg.mutable_mission()->set_altitude_m(h);
  if (!o.noise.empty()) {
    uavloc::config::Simulation::Noise n;
    std::string upper = o.noise;
    for (auto& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (!uavloc::config::Simulation::Noise_Parse(upper, &n))
      throw std::invalid_argument("--noise '" + o.noise + "': expected paper, white or none");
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
  sim::Flight flight(set, sim::MissionPath(sim::split_area(set.path, 1, 0)), gds, static_cast<uint64_t>(seed), 0);
  const double latency_s = set.pans.uart_latency_ms * 1e-3;
  while (const auto e = flight.next()) {
    clock.set(t0 + uavloc::s_to_ns(e->t_s));
    if (e->kind == sim::FlightEvent::Kind::kPose) {
      loc::Pose p;
      p.stamp_ns = t0 + uavloc::s_to_ns(e->t_s);
      p.enu_m = e->truth + e->error;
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
      t.samples.push_back({err, err <= est->bound_m, est->crb_m});
      if (o.per_gd)
        std::printf("  h %4.1f seed %3d %-6s %-8s err %6.3f (%+6.3f %+6.3f) bound %6.3f crb %6.3f\n",
                    h, seed, u.gd_id.c_str(), u.algorithm.c_str(), err, ev.x(), ev.y(), est->bound_m,
                    est->crb_m);
    } else {
      ++t.failed;
    }
  }
}

}  // namespace

int main(int argc, char** argv) try {
  const Options o = parse(argc, argv);
  auto cfg = uavloc::config::load(o.config);
  for (const auto& text : o.sets)
    if (!google::protobuf::TextFormat::MergeFromString(text, &cfg))
      throw std::invalid_argument("--set '" + text + "' is not valid station config text");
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
    std::map<std::string, Tally> tally;
    for (int seed = o.seed_first; seed <= o.seed_last; ++seed) {
      fly_one(cfg, h, seed, o, tally);
      std::fprintf(stderr, "\r  h %.0f m: seed %d/%d", h, seed - o.seed_first + 1,
                   o.seed_last - o.seed_first + 1);
    }
    std::fprintf(stderr, "\n");
    const double omni_mean = [&] {
      const auto it = tally.find("omni");
      if (it == tally.end() || it->second.samples.empty()) return std::numeric_limits<double>::quiet_NaN();
      double s = 0;
      for (const auto& x : it->second.samples) s += x.err_m;
      return s / static_cast<double>(it->second.samples.size());
    }();
    std::printf("\nh = %.0f m\n%-8s %7s %7s %7s %7s %7s %8s %7s %8s\n", h, "algo", "n", "failed",
                "mean", "rms", "p95", "in bound", "/omni", "rms/crb");
    for (const auto& [name, t] : tally) {
      std::vector<double> errs;
      double sum = 0, sq = 0, crb_sq = 0;
      int within = 0, crbs = 0;
      for (const auto& x : t.samples) {
        errs.push_back(x.err_m);
        sum += x.err_m;
        sq += x.err_m * x.err_m;
        within += x.within_bound ? 1 : 0;
        if (std::isfinite(x.crb_m)) {
          crb_sq += x.crb_m * x.crb_m;
          ++crbs;
        }
      }
      const double n = static_cast<double>(std::max<size_t>(1, t.samples.size()));
      const double ratio = sum / n / omni_mean, in_bound = within / n;
      const double rms_over_crb = crbs > 0 ? std::sqrt(sq / n) / std::sqrt(crb_sq / crbs) : 0;
      char h_txt[32];
      std::snprintf(h_txt, sizeof h_txt, "h = %.0f m: ", h);
      if (name == "robust" && o.max_robust_over_omni > 0)
        check(std::isfinite(ratio) && ratio <= o.max_robust_over_omni,
              h_txt + std::string("robust / omni mean error ") + std::to_string(ratio));
      if (name == "robust" && o.max_rms_over_crb > 0)
        check(crbs > 0 && rms_over_crb <= o.max_rms_over_crb,
              h_txt + std::string("robust RMSE / CRB ") + std::to_string(rms_over_crb));
      if (name == "omni" && o.min_omni_in_bound > 0)
        check(in_bound >= o.min_omni_in_bound, h_txt + std::string("omni within bound_m ") + std::to_string(in_bound));
      if (t.failed > 0 && (name == "robust" || name == "omni"))
        check(false, h_txt + name + " failed for " + std::to_string(t.failed) + " GDs");
      std::printf("%-8s %7zu %7d %7.3f %7.3f %7.3f %7.1f%% %7.2f", name.c_str(), t.samples.size(),
                  t.failed, sum / n, std::sqrt(sq / n), percentile(errs, 0.95), 100.0 * within / n,
                  sum / n / omni_mean);
      if (crbs > 0) std::printf(" %8.2f", std::sqrt(sq / n) / std::sqrt(crb_sq / crbs));
      std::printf("\n");
    }
  }
  if (failures > 0) {
    std::printf("%d check(s) failed\n", failures);
    return 1;
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "study_accuracy: %s\n", e.what());
  return 1;
}
