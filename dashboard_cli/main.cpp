// uavloc-dashboard: the mission monitor and final report (estimated vs true positions).
//
// A thin shell (STYLE 13): DDS readers for GroundTruth, MissionState, PositionEstimate, DronePose,
// RangeSample and ServiceHealth copy every sample into the DDS-free dashboard::Model on the service
// loop thread; the views (table, JSON, CSV, SVG, the live frame) render Snapshots of it. Modes:
// live (the full-screen view when stdout is a terminal, else a table every 2 s, until q or
// Ctrl-C), --once (settle, print one snapshot) and --until-complete (wait for the mission's final
// estimates, print the table; with --live the full-screen view until then; exit status 0/1/2).
#include <fcntl.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include "uavloc/runtime/cli_checks.hpp"
#include <spdlog/spdlog.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <set>
#include <optional>
#include <stdexcept>
#include <string>

#include "terminal.hpp"
#include "uavloc/dashboard/csv.hpp"
#include "uavloc/dashboard/json.hpp"
#include "uavloc/dashboard/live.hpp"
#include "uavloc/dashboard/model.hpp"
#include "uavloc/dashboard/snapshot.hpp"
#include "uavloc/dashboard/svg.hpp"
#include "uavloc/dashboard/table.hpp"
#include "uavloc/runtime/admission.hpp"
#include "uavloc/runtime/service.hpp"

namespace {

namespace db = uavloc::dashboard;
namespace dds = uavloc::dds;
using uavloc::Backlog;
using uavloc::CommonOptions;
using uavloc::configured_run_id;
using uavloc::RunScope;
using uavloc::Service;
using uavloc::WriterCheck;
using uavloc::ShutdownSignal;

constexpr const char* kKind = "dashboard";

struct Options {
  db::Mode mode = db::Mode::kLive;
  double settle_s = 2.0;
  double timeout_s = 600.0;
  std::string json_path;  // empty: no report file
  std::string csv_path;   // empty: no CSV
  std::string svg_path;   // empty: no picture
  std::string primary = "robust";  // the best estimator (README: Figures)
  bool full_screen = false;  // the live full-screen view (stdout is a terminal)
};

int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// --- wire -> view mapping (the only place that knows the IDL types) ---------------------------

db::MissionPhase to_view(uavloc_MissionPhase p) {
  switch (p) {
    case uavloc_PHASE_PLANNED: return db::MissionPhase::kPlanned;
    case uavloc_PHASE_FLYING: return db::MissionPhase::kFlying;
    case uavloc_PHASE_DONE: return db::MissionPhase::kDone;
  }
  return db::MissionPhase::kUnknown;
}

db::EstimateStatus to_view(uavloc_EstimateStatus s) {
  switch (s) {
    case uavloc_STATUS_INSUFFICIENT: return db::EstimateStatus::kInsufficient;
    case uavloc_STATUS_PROVISIONAL: return db::EstimateStatus::kProvisional;
    case uavloc_STATUS_FINAL: return db::EstimateStatus::kFinal;
    case uavloc_STATUS_FAILED: return db::EstimateStatus::kFailed;
  }
  return db::EstimateStatus::kInsufficient;
}

db::LinkState to_view(uavloc_LinkState l) {
  switch (l) {
    case uavloc_LINK_OK: return db::LinkState::kOk;
    case uavloc_LINK_LOST: return db::LinkState::kLost;
    case uavloc_LINK_UNKNOWN: break;
  }
  return db::LinkState::kUnknown;
}

db::ServiceState to_view(uavloc_ServiceState s) {
  switch (s) {
    case uavloc_SERVICE_STARTING: return db::ServiceState::kStarting;
    case uavloc_SERVICE_RUNNING: return db::ServiceState::kRunning;
    case uavloc_SERVICE_DEGRADED: return db::ServiceState::kDegraded;
    case uavloc_SERVICE_STOPPING: return db::ServiceState::kStopping;
  }
  return db::ServiceState::kStarting;
}

db::MissionView to_view(const uavloc_MissionState& m) {
  db::MissionView v;
  v.mission_id = m.mission_id;
  v.phase = to_view(m.phase);
  v.altitude_m = m.altitude_m;
  v.gd_height_m = m.gd_height_m;
  v.speed_mps = m.speed_mps;
  v.gd_count = m.gd_count;
  v.eps_s_m = m.eps_s_m;
  v.gamma_d_m = m.gamma_d_m;
  v.gamma_h_m = m.gamma_h_m;
  v.stamp_ns = m.stamp_ns;
  v.scan_spacing_m = m.scan_spacing_m;
  v.area_x_min_m = m.area_x_min_m;
  v.area_x_max_m = m.area_x_max_m;
  v.area_y_min_m = m.area_y_min_m;
  v.area_y_max_m = m.area_y_max_m;
  return v;
}

db::EstimateView to_view(const uavloc_PositionEstimate& e) {
  db::EstimateView v;
  v.x_m = e.x_m;
  v.y_m = e.y_m;
  v.bound_m = e.bound_m;
  v.crb_m = e.crb_m;
  v.n = e.measurements;
  v.status = to_view(e.status);
  v.reason = e.reason;
  v.stamp_ns = e.stamp_ns;
  v.cov_xx_m2 = e.cov_xx;
  v.cov_xy_m2 = e.cov_xy;
  v.cov_yy_m2 = e.cov_yy;
  return v;
}

db::DroneView to_view(const uavloc_DronePose& p) {
  db::DroneView v;
  v.drone_id = p.drone_id;
  v.x_m = p.x_m;
  v.y_m = p.y_m;
  v.z_m = p.z_m;
  v.link = to_view(p.link);
  v.fix_type = p.fix_type;
  v.stamp_ns = p.stamp_ns;
  return v;
}

db::ServiceView to_view(const uavloc_ServiceHealth& h, bool alive) {
  db::ServiceView v;
  v.service = h.service_id;
  v.kind = h.kind;
  v.alive = alive;
  v.state = to_view(h.state);
  for (uint32_t i = 0; i < h.counters._length; ++i) {
    v.counters[h.counters._buffer[i].name] = h.counters._buffer[i].value;
  }
  v.last_error = h.last_error;
  v.stamp_ns = h.stamp_ns;
  v.pid = h.pid;
  return v;
}

// Fails early (before any waiting) when an output file could not be written at exit.
void check_writable(const std::string& flag, const std::string& path) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw std::runtime_error(flag + ": cannot create " + tmp + ": " + std::strerror(errno));
  }
  ::close(fd);
  ::unlink(tmp.c_str());
}

class Dashboard {
 public:
  Dashboard(const CommonOptions& common, const uavloc::config::StationConfig& cfg,
            ShutdownSignal& shutdown, Options opt)
      : opt_(std::move(opt)),
        svc_(kKind, common, cfg, shutdown),
        truth_(svc_.participant()),
        missions_(svc_.participant()),
        estimates_(svc_.participant()),
        poses_(svc_.participant()),
        ranges_(svc_.participant()),
        health_(svc_.participant()),
        truth_rc_(truth_.reader.handle()),
        missions_rc_(missions_.reader.handle()),
        estimates_rc_(estimates_.reader.handle()),
        poses_rc_(poses_.reader.handle()),
        ranges_rc_(ranges_.reader.handle()),
        health_rc_(health_.reader.handle()),
        truth_check_(truth_.reader.handle(), "GroundTruth", svc_.health()),
        missions_check_(missions_.reader.handle(), "MissionState", svc_.health()),
        estimates_check_(estimates_.reader.handle(), "PositionEstimate", svc_.health()),
        poses_check_(poses_.reader.handle(), "DronePose", svc_.health()),
        ranges_check_(ranges_.reader.handle(), "RangeSample", svc_.health()),
        health_check_(health_.reader.handle(), "ServiceHealth", svc_.health()),
        run_(svc_.health(), cfg.mission().mission_id(), configured_run_id(common)),
        truth_in_(svc_.health().counter("truth_in")),
        missions_in_(svc_.health().counter("missions_in")),
        estimates_in_(svc_.health().counter("estimates_in")),
        poses_in_(svc_.health().counter("poses_in")),
        ranges_in_(svc_.health().counter("ranges_in")),
        health_in_(svc_.health().counter("health_in")) {
    // Only the config's GDs (and its localizer.algorithms, when listed) are shown (issue 15).
    std::set<std::string> gds, algorithms;
    for (const auto& g : cfg.gd()) gds.insert(g.id());
    for (const auto& a : cfg.localizer().algorithms()) algorithms.insert(a);
    model_.restrict_to(std::move(gds), std::move(algorithms));
    svc_.on_readable(truth_rc_.handle(), [this] { take_truth(); });
    svc_.on_readable(missions_rc_.handle(), [this] { take_missions(); });
    svc_.on_readable(estimates_rc_.handle(), [this] { take_estimates(); });
    svc_.on_readable(poses_rc_.handle(), [this] { take_poses(); });
    svc_.on_readable(ranges_rc_.handle(), [this] { take_ranges(); });
    svc_.on_readable(health_rc_.handle(), [this] { take_health(); });
  }

  int run() {
    const db::RunPolicy policy(opt_.mode, steady_ns(), opt_.settle_s, opt_.timeout_s, opt_.primary);
    db::Decision decision = db::Decision::kContinue;
    svc_.every(std::chrono::milliseconds(200), [&] {
      if (decision != db::Decision::kContinue) return;
      decision = policy.decide(steady_ns(), snapshot());
      if (decision != db::Decision::kContinue) svc_.stop();
    });
    if (opt_.mode == db::Mode::kUntilComplete && !opt_.full_screen) {
      svc_.every(std::chrono::seconds(2), [&] {
        std::fprintf(stderr, "waiting: %s\n", db::progress_line(snapshot(), opt_.primary).c_str());
      });
    }
    std::optional<db::Terminal> term;
    db::LiveOptions live;
    live.primary = opt_.primary;
    if (opt_.full_screen) {
      term.emplace(STDIN_FILENO, STDOUT_FILENO);
      live.colour = db::colour_supported(STDOUT_FILENO);
      int64_t last_draw_ns = 0;
      bool clear = true;
      // Keys and resizes are looked at every 100 ms, the frame redrawn every 500 ms or at once
      // after a key or a resize.
      svc_.every(std::chrono::milliseconds(100), [&] {
        const db::Snapshot s = snapshot();
        bool changed = false;
        for (const char key : term->read_keys()) {
          const db::KeyAction a = db::apply_key(key, s, live);
          if (a == db::KeyAction::kQuit) {
            quit_ = true;
            svc_.stop();
            return;
          }
          changed = changed || a == db::KeyAction::kChanged;
        }
        if (db::Terminal::take_resized()) changed = clear = true;
        const int64_t now = steady_ns();
        if (!changed && now - last_draw_ns < 500'000'000) return;
        term->size(live.width, live.height);
        term->draw(db::render_live(s, live), clear);
        clear = false;
        last_draw_ns = now;
      });
    } else if (opt_.mode == db::Mode::kLive) {
      svc_.every(std::chrono::seconds(2), [&] {
        std::fputs(db::render_table(snapshot(), opt_.primary).c_str(), stdout);
        std::fputs("\n", stdout);
        std::fflush(stdout);
      });
    }
    svc_.run();

    // Whatever arrived between the last wake-up and the stop belongs in the report.
    take_truth();
    take_missions();
    take_estimates();
    take_poses();
    take_ranges();
    take_health();
    term.reset();  // back to the normal screen before anything is printed
    const db::Snapshot s = snapshot();
    // Data taken in that last drain may have completed the mission just at the deadline.
    if (quit_) spdlog::info("quit from the live view");
    const bool timed_out =
        decision == db::Decision::kTimedOut && !db::is_complete(s, opt_.primary);
    if (timed_out) {
      spdlog::warn("timed out after {} s before the mission was complete", opt_.timeout_s);
    }
    if (opt_.mode != db::Mode::kLive || opt_.full_screen) {
      std::fputs(db::render_table(s, opt_.primary).c_str(), stdout);
      std::fflush(stdout);
    }
    if (!opt_.json_path.empty()) {
      db::write_file_atomic(opt_.json_path, db::report_json(s, {opt_.primary}));
      spdlog::info("report written to {}", opt_.json_path);
    }
    if (!opt_.csv_path.empty()) {
      db::write_file_atomic(opt_.csv_path, db::render_csv(s, opt_.primary));
      spdlog::info("CSV written to {}", opt_.csv_path);
    }
    if (!opt_.svg_path.empty()) {
      db::write_file_atomic(opt_.svg_path, db::render_svg(s, opt_.primary));
      spdlog::info("map picture written to {}", opt_.svg_path);
    }
    return db::exit_status(s, opt_.primary, timed_out);
  }

 private:
  db::Snapshot snapshot() const {
    return model_.snapshot(uavloc::SystemClock::instance().now_ns());
  }

  // A sample of this run from an allowed writer reaches `apply`; one that comes before the run is
  // known waits in `early` (admission.hpp).
  template <class T, class F>
  void admit(const dds::Sample<T>& s, WriterCheck& check, Backlog<T>& early, F&& apply) {
    if (!s.info.valid_data || !check.allowed(s.info)) return;
    if (!run_.known()) {
      early.push(s.data);
    } else if (run_.accept(s.data.run_id, dds::TopicTraits<T>::name())) {
      apply(s.data);
    }
  }
  template <class T, class F>
  void replay_early(Backlog<T>& early, F&& apply) {
    early.drain([&](const T& d) {
      if (run_.accept(d.run_id, dds::TopicTraits<T>::name())) apply(d);
    });
  }

  void apply_truth(const uavloc_GroundTruth& d) {
    ++truth_in_;
    model_.set_truth(d.gd_id, d.x_m, d.y_m, d.z_m);
  }
  void apply_estimate(const uavloc_PositionEstimate& d) {
    ++estimates_in_;
    model_.set_estimate(d.gd_id, d.algorithm, to_view(d));
  }
  void apply_pose(const uavloc_DronePose& d) {
    ++poses_in_;
    model_.set_drone(to_view(d));
  }
  // RangeSample is deep and transient-local like DronePose: a late start gets the whole mission's
  // backlog, drained here; only the newest stamp per GD is kept (the "last range" column).
  void apply_range(const uavloc_RangeSample& d) {
    ++ranges_in_;
    model_.set_range(d.gd_id, d.stamp_ns);
  }

  void take_truth() {
    truth_.reader.take([&](const dds::Sample<uavloc_GroundTruth>& s) {
      admit(s, truth_check_, early_truth_, [&](const auto& d) { apply_truth(d); });
    }, truth_rc_.handle());
  }

  void take_missions() {
    missions_.reader.take([&](const dds::Sample<uavloc_MissionState>& s) {
      if (!s.info.valid_data || !missions_check_.allowed(s.info)) return;
      const bool was_known = run_.known();
      if (!run_.accept_mission(s.data)) return;
      ++missions_in_;
      model_.set_mission(to_view(s.data));
      if (!was_known) {
        replay_early(early_truth_, [&](const auto& d) { apply_truth(d); });
        replay_early(early_estimates_, [&](const auto& d) { apply_estimate(d); });
        replay_early(early_poses_, [&](const auto& d) { apply_pose(d); });
        replay_early(early_ranges_, [&](const auto& d) { apply_range(d); });
      }
    }, missions_rc_.handle());
  }

  void take_estimates() {
    estimates_.reader.take([&](const dds::Sample<uavloc_PositionEstimate>& s) {
      admit(s, estimates_check_, early_estimates_, [&](const auto& d) { apply_estimate(d); });
    }, estimates_rc_.handle());
  }

  void take_poses() {
    poses_.reader.take([&](const dds::Sample<uavloc_DronePose>& s) {
      admit(s, poses_check_, early_poses_, [&](const auto& d) { apply_pose(d); });
    }, poses_rc_.handle());
  }

  void take_ranges() {
    ranges_.reader.take([&](const dds::Sample<uavloc_RangeSample>& s) {
      admit(s, ranges_check_, early_ranges_, [&](const auto& d) { apply_range(d); });
    }, ranges_rc_.handle());
  }

  // alive = the instance is ALIVE. A writer that goes away (clean exit: NOT_ALIVE_NO_WRITERS) or
  // stops asserting liveliness for qos::kHealthLease (crash, SIGKILL) or disposes its instance
  // makes it not alive; such a state change may come as an invalid sample that carries no data,
  // hence the instance handle -> service id map.
  void take_health() {
    health_.reader.take([&](const dds::Sample<uavloc_ServiceHealth>& s) {
      const bool alive = s.info.instance_state == DDS_IST_ALIVE;
      if (!s.info.valid_data) {
        const auto it = service_by_instance_.find(s.info.instance_handle);
        if (it != service_by_instance_.end()) model_.set_service_alive(it->second, alive);
        return;
      }
      if (!health_check_.allowed(s.info)) return;
      ++health_in_;
      if (svc_.id() == s.data.service_id) return;  // not our own health
      service_by_instance_[s.info.instance_handle] = s.data.service_id;
      model_.set_service(to_view(s.data, alive));
    }, health_rc_.handle());
  }

  Options opt_;
  Service svc_;  // first DDS member: its participant outlives every reader below
  dds::Subscription<uavloc_GroundTruth> truth_;
  dds::Subscription<uavloc_MissionState> missions_;
  dds::Subscription<uavloc_PositionEstimate> estimates_;
  // Every pose, not just the latest, with the topic's deep history: the drone's track on the map
  // and its progress along the path are built from the whole stream (a late start drains the
  // transient-local backlog).
  dds::Subscription<uavloc_DronePose> poses_;
  dds::Subscription<uavloc_RangeSample> ranges_;
  dds::Subscription<uavloc_ServiceHealth> health_;
  dds::ReadCondition truth_rc_, missions_rc_, estimates_rc_, poses_rc_, ranges_rc_, health_rc_;
  WriterCheck truth_check_, missions_check_, estimates_check_, poses_check_, ranges_check_, health_check_;
  RunScope run_;
  Backlog<uavloc_GroundTruth> early_truth_;
  Backlog<uavloc_PositionEstimate> early_estimates_;
  Backlog<uavloc_DronePose> early_poses_;
  Backlog<uavloc_RangeSample> early_ranges_;
  std::atomic<uint64_t>& truth_in_;
  std::atomic<uint64_t>& missions_in_;
  std::atomic<uint64_t>& estimates_in_;
  std::atomic<uint64_t>& poses_in_;
  std::atomic<uint64_t>& ranges_in_;
  std::atomic<uint64_t>& health_in_;
  db::Model model_;
  std::map<dds_instance_handle_t, std::string> service_by_instance_;
  bool quit_ = false;  // q typed in the live view
};

}  // namespace

int main(int argc, char** argv) {
  ShutdownSignal shutdown;  // first: blocks SIGINT/SIGTERM before any thread exists

  CLI::App app{
      "uavloc-dashboard: monitor of a uavloc mission and its final report.\n"
      "Reads GroundTruth, MissionState, PositionEstimate, DronePose, RangeSample and ServiceHealth\n"
      "and shows, per ground device, the true position next to the primary algorithm's estimate,\n"
      "its error and bound, then per-algorithm error statistics, the drones and the services.\n"
      "Modes: live (default: the full-screen view when stdout is a terminal, refreshed twice a\n"
      "second, keys q quit, a/A algorithm shown, s sort rows by id/error/age, m full-screen map;\n"
      "otherwise a table every 2 s; until q or Ctrl-C), --once, --until-complete (add --live for\n"
      "the full-screen view until the mission is complete). Colour only on a terminal with a\n"
      "TERM other than dumb and NO_COLOR unset. --json, --csv, --svg write files at exit.\n"
      "Exit status: 0 every GD known from GroundTruth has a final estimate by the primary\n"
      "algorithm, 1 some have not (or an error occurred), 2 --until-complete timed out."};
  CommonOptions common;
  uavloc::add_common_options(app, common);
  Options opt;
  bool once = false, until_complete = false;
  auto* once_opt = app.add_flag("--once", once,
                                "Wait --settle seconds for discovery and the transient-local data, "
                                "print one snapshot and exit");
  auto* until_opt =
      app.add_flag("--until-complete", until_complete,
                   "Wait until MissionState is done and every GD has a final or failed estimate "
                   "from every algorithm seen (and the primary one), print the table and exit; "
                   "prints progress to stderr every 2 s");
  until_opt->excludes(once_opt);
  app.add_option("--settle", opt.settle_s, "With --once: seconds to wait before the snapshot")
      ->check(uavloc::cli::range(0, 3600))
      ->capture_default_str()
      ->needs(once_opt);
  app.add_option("--timeout", opt.timeout_s,
                 "With --until-complete: give up after this many seconds (table printed, report "
                 "written with \"complete\": false, exit status 2)")
      ->check(uavloc::cli::range(0.001, 1e7))
      ->capture_default_str()
      ->needs(until_opt);
  app.add_option("--json", opt.json_path,
                 "Write the JSON report to FILE at exit (via FILE.tmp and a rename)")
      ->type_name("FILE");
  app.add_option("--primary", opt.primary,
                 "Algorithm whose estimates fill the table and decide the exit status")
      ->type_name("ALG")
      ->capture_default_str()
      ->check([](const std::string& a) -> std::string {
        if (a.empty() || a.size() > 31) return "must be 1 to 31 characters (an IDL algorithm name)";
        return {};
      });
  app.add_option("--csv", opt.csv_path,
                 "Write one CSV row per GD and algorithm to FILE at exit (via FILE.tmp)")
      ->type_name("FILE");
  app.add_option("--svg", opt.svg_path,
                 "Write the map picture (area, drone track, true positions, every algorithm's "
                 "estimates with error lines, robust 95 % ellipses, legend, scale bar) to FILE at "
                 "exit (via FILE.tmp)")
      ->type_name("FILE");
  bool live_flag = false;
  app.add_flag("--live", live_flag,
               "Full-screen live view (stdout must be a terminal); with --until-complete it lasts "
               "until the mission is complete, then the final table is printed")
      ->excludes(once_opt);
  CLI11_PARSE(app, argc, argv);
  if (once) opt.mode = db::Mode::kOnce;
  if (until_complete) opt.mode = db::Mode::kUntilComplete;
  const bool stdout_tty = ::isatty(STDOUT_FILENO) != 0;
  if (live_flag && !stdout_tty) {
    std::fprintf(stderr, "--live: stdout is not a terminal (use --until-complete or --once)\n");
    return 2;
  }
  opt.full_screen = live_flag || (opt.mode == db::Mode::kLive && stdout_tty);

  uavloc::setup_logging(common.log_level, kKind);
  // Log lines on the terminal would scroll the full-screen view: only errors get through then.
  if (opt.full_screen && ::isatty(STDERR_FILENO) &&
      spdlog::get_level() < spdlog::level::err) {
    spdlog::set_level(spdlog::level::err);
  }
  return uavloc::run_main(kKind, [&] {
    if (!opt.json_path.empty()) check_writable("--json", opt.json_path);
    if (!opt.csv_path.empty()) check_writable("--csv", opt.csv_path);
    if (!opt.svg_path.empty()) check_writable("--svg", opt.svg_path);
    const auto cfg = uavloc::config::load(common.config_path);
    Dashboard dashboard(common, cfg, shutdown, opt);
    return dashboard.run();
  });
}
