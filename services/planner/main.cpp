// uavloc-plan: writes the configured mission's path as flight plans for the real drone — a
// QGroundControl `.plan` (JSON) and a QGC WPL 110 `.waypoints` file — from the same config and
// path code uavloc-field-sim flies, so the simulated and the flown path are the same.
#include <CLI/CLI.hpp>

#include "uavloc/runtime/cli_checks.hpp"
#include <spdlog/spdlog.h>

#include <fstream>

#include "uavloc/plan/qgc_plan.hpp"
#include "uavloc/runtime/service.hpp"
#include "uavloc/sim/sim_config.hpp"

namespace {

using namespace uavloc;

struct Options {
  std::string config_path;
  std::string log_level = "info";
  std::string out_prefix = "mission";
  double altitude_m = 0;
  unsigned drones = 0;
  int drone_index = -1;  // -1: every drone
};

void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("cannot open " + path + " for writing");
  f << text;
  if (!f.flush()) throw std::runtime_error("writing " + path + " failed");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "uavloc-plan: writes the mission's path (the paper's vertical scans at h + h0 above HOME, takeoff\n"
      "at HOME, return to HOME) as a QGroundControl .plan file and a QGC WPL 110 .waypoints file.\n"
      "With several drones (config simulation.drones or --drones), one pair per drone: PREFIX-<I>.plan ..."};
  Options o;
  app.add_option("--config", o.config_path, "Station config (protobuf text; default: the embedded paper testbed)");
  app.add_option("--log-level", o.log_level, "trace, debug, info, warn, error, critical, off")->capture_default_str();
  app.add_option("-o,--out", o.out_prefix, "Output path prefix: writes PREFIX.plan and PREFIX.waypoints")
      ->capture_default_str();
  app.add_option("--altitude", o.altitude_m, "Flight altitude h above the GDs in metres (default: config)")
      ->check(uavloc::cli::positive());
  app.add_option("--drones", o.drones, "Drones splitting the area (default: config simulation.drones, 1)")
      ->check(uavloc::cli::range(1, 16));
  app.add_option("--drone-index", o.drone_index, "Write only this drone's plan (0-based)")->check(uavloc::cli::non_negative());
  CLI11_PARSE(app, argc, argv);
  setup_logging(o.log_level, "plan");
  return run_main("plan", [&] {
    const auto cfg = config::load(o.config_path);
    auto set = sim::settings_from_config(cfg, o.altitude_m);
    // The plan flies from and back to HOME (its takeoff item is HOME): simulation.launch_east_m /
    // launch_north_m only move the simulated drone's launch (a fault the mismatch suite injects).
    set.path.home_xy.setZero();
    if (o.drones > 0) set.drones = o.drones;
    if (o.drone_index >= static_cast<int>(set.drones)) {
      throw std::invalid_argument("--drone-index must be below the number of drones (" + std::to_string(set.drones) +
                                  ")");
    }
    const geo::Geodetic home{cfg.home().lat_deg(), cfg.home().lon_deg(), cfg.home().alt_m()};
    for (unsigned i = 0; i < set.drones; ++i) {
      if (o.drone_index >= 0 && static_cast<unsigned>(o.drone_index) != i) continue;
      const sim::MissionPath path(sim::split_area(set.path, static_cast<int>(set.drones), static_cast<int>(i)));
      const auto plan = plan::build_plan(path, home, set.speed_mps, set.climb_rate_mps);
      const std::string prefix = set.drones > 1 ? o.out_prefix + "-" + std::to_string(i) : o.out_prefix;
      write_file(prefix + ".plan", plan::to_qgc_plan_json(plan));
      write_file(prefix + ".waypoints", plan::to_wpl110(plan));
      spdlog::info("wrote {0}.plan and {0}.waypoints: {1} items, {2} scans at {3} m above HOME, {4:.0f} m of path",
                   prefix, plan.items.size(), path.scan_xs().size(), set.h_m + set.path.gd_height_m,
                   path.length_m());
    }
    return EXIT_SUCCESS;
  });
}
