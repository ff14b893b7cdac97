// uavloc-localizer: the DDS shell around uavloc_localization.
//
// Subscribes DronePose, RangeSample and MissionState (never GroundTruth), publishes one
// PositionEstimate per (GD, algorithm). The readers inherit the topics' deep transient-local
// history, so a localizer started late receives the whole flight and reaches the same estimates.
// It works for one mission run (the first authorised MissionState of the config's mission, or
// --run-id): samples of other runs and of writers the access table does not allow are refused,
// counted and logged once (admission.hpp); samples that come before the run is known wait for it.
#include <CLI/CLI.hpp>

#include "uavloc/runtime/cli_checks.hpp"
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <cstdlib>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "uavloc/localization/localizer.hpp"
#include "uavloc/localizer_config/params.hpp"
#include "uavloc/localization/shard.hpp"
#include "uavloc/runtime/admission.hpp"
#include "uavloc/runtime/service.hpp"

namespace {

namespace loc = uavloc::localization;
constexpr const char* kKind = "localizer";

struct Options {
  loc::ParamOverrides params;
  std::string shard = "0/1";
};

// Bias of the signed time-offset counter (ServiceHealth counters are unsigned): value - 1e6 is the
// offset in microseconds (clamped to +-1 s).
constexpr int64_t kOffsetBias_us = 1000000;

loc::Pose to_pose(const uavloc_DronePose& d) {
  loc::Pose p;
  p.stamp_ns = d.stamp_ns;
  p.enu_m = {d.x_m, d.y_m, d.z_m};
  // The gateway clears `usable` without a fix; a lost link makes the position stale as well.
  p.usable = d.usable && d.link != uavloc_LINK_LOST && p.enu_m.allFinite();
  return p;
}

loc::Range to_range(const uavloc_RangeSample& r) {
  return loc::Range{r.drone_id, r.gd_id, r.stamp_ns, r.slant_m, r.quality};
}

uavloc_EstimateStatus to_dds(loc::Status s) {
  switch (s) {
    case loc::Status::kInsufficient: return uavloc_STATUS_INSUFFICIENT;
    case loc::Status::kProvisional: return uavloc_STATUS_PROVISIONAL;
    case loc::Status::kFinal: return uavloc_STATUS_FINAL;
    case loc::Status::kFailed: return uavloc_STATUS_FAILED;
  }
  return uavloc_STATUS_FAILED;
}

uavloc_PositionEstimate to_dds(const loc::EstimateUpdate& u) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  uavloc_PositionEstimate e{};
  uavloc::dds::copy_str(e.gd_id, u.gd_id);
  uavloc::dds::copy_str(e.algorithm, u.algorithm);
  e.stamp_ns = u.stamp_ns;
  e.z_m = u.z_m;
  e.status = to_dds(u.status);
  if (const auto* est = std::get_if<loc::Estimate>(&u.result)) {
    e.x_m = est->xy_m.x();
    e.y_m = est->xy_m.y();
    e.cov_xx = est->cov_m2(0, 0);
    e.cov_xy = est->cov_m2(0, 1);
    e.cov_yy = est->cov_m2(1, 1);
    e.bound_m = est->bound_m;
    e.crb_m = est->crb_m;
    e.measurements = static_cast<uint32_t>(est->measurements_used);
    uavloc::dds::copy_str(e.reason, est->note);  // what a localized estimate rests on, if noted
  } else {
    const auto& nl = std::get<loc::NotLocalized>(u.result);
    e.x_m = e.y_m = e.cov_xx = e.cov_xy = e.cov_yy = e.bound_m = e.crb_m = nan;
    e.measurements = static_cast<uint32_t>(nl.measurements_usable);
    uavloc::dds::copy_str(e.reason, nl.reason);
  }
  return e;
}

std::string algorithm_help() {
  std::string s = "Algorithms to run, comma separated or repeated; each publishes its own "
                  "estimates:";
  for (const auto& a : loc::algorithms())
    s += "\n  " + std::string(a.name) + ": " + std::string(a.summary);
  return s;
}

int run(const uavloc::CommonOptions& common, const Options& opt, uavloc::ShutdownSignal& shutdown) {
  uavloc::setup_logging(common.log_level, kKind);
  const auto cfg = uavloc::config::load(common.config_path);

  std::string shard_error;
  const auto shard = loc::parse_shard(opt.shard, &shard_error);
  if (!shard) throw std::invalid_argument(shard_error);
  // Every GD is known to every shard (the others' ranges feed the drone's drift estimate); the
  // shard publishes its own.
  std::vector<loc::GroundDeviceInfo> gds = loc::ground_devices(cfg, [](const std::string&) { return true; });
  for (auto& g : gds) g.owned = shard->owns(g.id);
  if (std::none_of(gds.begin(), gds.end(), [](const loc::GroundDeviceInfo& g) { return g.owned; }))
    throw std::invalid_argument("shard " + opt.shard + " owns none of the config's " +
                                std::to_string(cfg.gd_size()) + " GDs (use fewer shards)");
  const loc::LocalizerParams params = loc::params_from_config(cfg, opt.params);
  loc::Localizer localizer(gds, params, uavloc::SystemClock::instance());

  uavloc::Service svc(kKind, common, cfg, shutdown);
  namespace dds = uavloc::dds;
  dds::Subscription<uavloc_DronePose> poses(svc.participant());
  dds::Subscription<uavloc_RangeSample> ranges(svc.participant());
  dds::Subscription<uavloc_MissionState> missions(svc.participant());
  dds::Publication<uavloc_PositionEstimate> estimates(svc.participant());
  const dds::ReadCondition pose_rc(poses.reader.handle());
  const dds::ReadCondition range_rc(ranges.reader.handle());
  const dds::ReadCondition mission_rc(missions.reader.handle());
  uavloc::WriterCheck pose_check(poses.reader.handle(), "DronePose", svc.health());
  uavloc::WriterCheck range_check(ranges.reader.handle(), "RangeSample", svc.health());
  uavloc::WriterCheck mission_check(missions.reader.handle(), "MissionState", svc.health());
  uavloc::RunScope run(svc.health(), cfg.mission().mission_id(), uavloc::configured_run_id(common));
  uavloc::Backlog<uavloc_DronePose> early_poses;
  uavloc::Backlog<uavloc_RangeSample> early_ranges;

  auto& health = svc.health();
  auto& c_poses = health.counter("poses");
  auto& c_ranges = health.counter("ranges");
  auto& c_measurements = health.counter("measurements");
  auto& c_pending = health.counter("pending_ranges");
  auto& c_published = health.counter("estimates_published");
  auto& c_other_shard = health.counter("ranges_other_shard");
  auto& c_offset = health.counter("uwb_offset_us_plus_1e6");
  auto& c_offset_gds = health.counter("uwb_offset_gds");
  auto& c_offset_applied = health.counter("uwb_offset_applied");
  auto& c_drift_gds = health.counter("drift_gds");
  auto& c_drift_fixes = health.counter("drift_reference_samples");
  auto& c_refs_dropped = health.counter("drift_references_dropped");
  auto& c_gps_drift = health.counter("gps_drift_sigma_mm");
  auto& c_gps_tau = health.counter("gps_correlation_ds");
  auto& c_gps_white = health.counter("gps_white_sigma_mm");
  auto& c_drift_off = health.counter("drift_unavailable");
  c_offset = kOffsetBias_us;
  c_offset_applied = params.apply_time_offset ? 1 : 0;
  uint64_t other_shard = 0;
  bool offset_logged = false;
  auto report_offset = [&] {
    if (const auto& t = localizer.time_offset()) {
      const auto us = static_cast<int64_t>(std::llround(t->offset_s * 1e6));
      c_offset = static_cast<uint64_t>(std::clamp<int64_t>(us, -kOffsetBias_us, kOffsetBias_us) +
                                       kOffsetBias_us);
      c_offset_gds = t->gds;
    }
  };
  std::vector<std::atomic<uint64_t>*> c_rejected;
  for (size_t i = 0; i < loc::kRejectReasonCount; ++i)
    c_rejected.push_back(&health.counter(
        "rejected_" + std::string(loc::to_string(static_cast<loc::RejectReason>(i)))));
  std::vector<std::atomic<uint64_t>*> c_pose_rejected;
  for (size_t i = 0; i < loc::kPoseRejectCount; ++i)
    c_pose_rejected.push_back(&health.counter(
        "pose_rejected_" + std::string(loc::to_string(static_cast<loc::PoseReject>(i)))));
  // Implausible input is logged at most once a second per reason, with the count since.
  struct Noted {
    uint64_t logged = 0;
    std::chrono::steady_clock::time_point at{};
  };
  std::map<std::string, Noted> noted;
  auto note = [&](const std::string& what, uint64_t total) {
    auto& n = noted[what];
    const auto now = std::chrono::steady_clock::now();
    if (total == n.logged || now - n.at < std::chrono::seconds(1)) return;
    spdlog::warn("refused {} {} (implausible; {} in all)", total - n.logged, what, total);
    n.logged = total;
    n.at = now;
  };

  auto publish = [&] {
    // Nothing is published before the run is known: every estimate carries its run.
    if (!run.known()) return;
    for (const auto& u : localizer.poll()) {
      auto e = to_dds(u);
      e.run_id = run.id();
      estimates.writer.write(e);
      ++c_published;
      if (u.status == loc::Status::kFinal) {
        const auto& e = std::get<loc::Estimate>(u.result);
        // Also logged here with the CRB (PositionEstimate.crb_m, robust only), for the record.
        spdlog::info("FINAL {} {}: x={:.2f} y={:.2f} z={:.2f} m, bound {:.2f} m, {} measurements{}",
                     u.gd_id, u.algorithm, e.xy_m.x(), e.xy_m.y(), u.z_m, e.bound_m,
                     e.measurements_used,
                     std::isfinite(e.crb_m) ? fmt::format(", CRB {:.3f} m", e.crb_m) : "");
      } else if (u.status == loc::Status::kFailed) {
        spdlog::info("FAILED {} {}: {}", u.gd_id, u.algorithm,
                     std::get<loc::NotLocalized>(u.result).reason);
      }
    }
    const auto& st = localizer.association();
    c_poses = st.poses;
    c_ranges = st.ranges;
    c_measurements = st.measurements;
    c_pending = localizer.pending_ranges();
    c_other_shard = other_shard;
    report_offset();
    const bool finalized = localizer.finalized();
    if (finalized && !offset_logged) {
      if (const auto& t = localizer.time_offset()) {
        spdlog::info("UWB-to-pose time offset: {:+.1f} ms from {} GDs (residuals {:.3f} m^2, "
                     "{:.3f} at 0), {}",
                     t->offset_s * 1e3, t->gds, t->rss_m2, t->rss_at_zero_m2,
                     params.apply_time_offset ? "applied" : "not applied");
      }
    }
    if (finalized && !offset_logged) {
      if (const auto& d = localizer.drift()) {
        size_t knots = 0;
        double max_m = 0;
        for (const auto& [id, dd] : d->drones) {
          knots += dd.knots.size();
          for (const auto& k : dd.knots) max_m = std::max(max_m, k.norm());
        }
        spdlog::info("GPS drift: estimated jointly from {} GDs, {} measurements and {} ground reference "
                     "samples ({} knots, largest {:.2f} m, slant residuals {:.3f} m RMS, chi2 {:.2f} per "
                     "measurement, {} models tried); {}",
                     d->gds.size(), d->measurements, d->fixes, knots, max_m, d->rms_residual_m,
                     d->chi2_per_measurement, d->models_tried, d->note);
        for (const auto& r : d->references)
          spdlog::log(r.used ? spdlog::level::info : spdlog::level::warn,
                      "ground reference {} {}: {} samples, mean offset ({:+.2f}, {:+.2f}) m, chi2 {:.1f}: {}",
                      r.drone_id, r.phase, r.samples, r.mean_m.x(), r.mean_m.y(), r.chi2,
                      r.used ? "used" : r.why);
      } else if (params.drift.correlation_s > 0) {
        spdlog::warn("GPS drift: not estimated ({}); robust falls back to per-GD fits",
                     localizer.drift_unavailable());
      }
    }
    c_drift_fixes = localizer.drift() ? localizer.drift()->fixes : 0;
    if (const auto& d = localizer.drift()) {
      c_refs_dropped = static_cast<uint64_t>(std::count_if(d->references.begin(), d->references.end(),
                                                           [](const auto& r) { return !r.used; }));
      c_gps_drift = static_cast<uint64_t>(std::llround(d->model.drift_sigma_m * 1e3));
      c_gps_tau = static_cast<uint64_t>(std::llround(d->model.correlation_s * opt.params.time_scale * 10));
      c_gps_white = static_cast<uint64_t>(std::llround(d->model.white_sigma_m * 1e3));
    }
    c_drift_off = !localizer.drift() && params.drift.correlation_s > 0 ? 1 : 0;
    c_drift_gds = localizer.drift() ? localizer.drift()->gds.size() : 0;
    offset_logged = finalized;
    for (size_t i = 0; i < loc::kRejectReasonCount; ++i) *c_rejected[i] = st.rejected[i];
    for (size_t i = 0; i < loc::kPoseRejectCount; ++i) {
      *c_pose_rejected[i] = st.poses_rejected[i];
      note("poses: " + std::string(loc::to_string(static_cast<loc::PoseReject>(i))), st.poses_rejected[i]);
    }
    for (const auto r : {loc::RejectReason::kImplausibleSlant, loc::RejectReason::kFromFuture, loc::RejectReason::kBadSlant})
      note("ranges: " + std::string(loc::to_string(r)), st.rejected_by(r));
  };

  auto add_pose = [&](const uavloc_DronePose& p) {
    if (run.accept(p.run_id, "DronePose")) localizer.add_pose(p.drone_id, to_pose(p));
  };
  auto add_range = [&](const uavloc_RangeSample& r) {
    if (!run.accept(r.run_id, "RangeSample")) return;
    if (!shard->owns(r.gd_id)) ++other_shard;  // used for the drift, not published
    localizer.add_range(to_range(r));
  };
  auto take_poses = [&] {
    poses.reader.take(
        [&](const dds::Sample<uavloc_DronePose>& s) {
          if (!s.info.valid_data || !pose_check.allowed(s.info)) return;
          if (run.known()) add_pose(s.data);
          else early_poses.push(s.data);
        },
        pose_rc.handle());
  };
  auto take_ranges = [&] {
    ranges.reader.take(
        [&](const dds::Sample<uavloc_RangeSample>& s) {
          if (!s.info.valid_data || !range_check.allowed(s.info)) return;
          if (run.known()) add_range(s.data);
          else early_ranges.push(s.data);
        },
        range_rc.handle());
  };
  svc.on_readable(pose_rc.handle(), [&] {
    take_poses();
    publish();
  });
  svc.on_readable(range_rc.handle(), [&] {
    take_ranges();
    publish();
  });
  svc.on_readable(mission_rc.handle(), [&] {
    missions.reader.take(
        [&](const dds::Sample<uavloc_MissionState>& s) {
          if (!s.info.valid_data || !mission_check.allowed(s.info)) return;
          if (!run.accept_mission(s.data)) return;
          if (early_poses.size() + early_ranges.size() > 0) {
            spdlog::info("run {} known: {} poses and {} ranges that came first", uavloc::format_run_id(run.id()),
                         early_poses.size(), early_ranges.size());
            early_poses.drain(add_pose);
            early_ranges.drain(add_range);
          }
          // The flown mission's accuracies (its altitude may differ from the config's).
          localizer.set_rolling_accuracy(s.data.gamma_d_m);
          const bool done = s.data.phase == uavloc_PHASE_DONE;
          if (done != localizer.mission_done()) {
            if (done) {
              spdlog::info("mission '{}' done: final estimates in {:.1f} s", s.data.mission_id,
                           params.final_grace_s);
            } else {
              spdlog::info("mission '{}' {}: provisional estimates", s.data.mission_id,
                           s.data.phase == uavloc_PHASE_FLYING ? "flying" : "planned");
            }
          }
          localizer.set_mission_done(done, done ? std::optional<int64_t>(s.data.stamp_ns) : std::nullopt);
        },
        mission_rc.handle());
    publish();
  });
  // What arrived while the last estimates were computed is taken first: finals are made only
  // once nothing of the flight is waiting (a late localizer is still receiving its history).
  svc.every(std::chrono::milliseconds(100), [&] {
    take_poses();
    take_ranges();
    publish();
  });
  svc.every(std::chrono::seconds(5), [&] {
    if (localizer.finalized()) return;  // estimated once more at finalization
    localizer.update_time_offset();
    report_offset();
  });

  std::string names;
  for (const auto& a : params.algorithms) names += (names.empty() ? "" : ",") + a;
  const auto owned = std::count_if(gds.begin(), gds.end(), [](const loc::GroundDeviceInfo& g) { return g.owned; });
  spdlog::info("localizing {} of {} GDs (shard {}) with {} (d_min {:.1f} m, d {:.1f} +- {:.1f} m, beta "
               "{:.0f} deg, max pose gap {:.2f} s, range latency {:.1f} ms, time offset {}, drift {})",
               owned, gds.size(), opt.shard, names, params.algorithm.min_ground_distance_m,
               params.algorithm.target_ground_m, params.algorithm.ground_tolerance_m,
               params.algorithm.min_angle_deg, params.association.max_pose_gap_s,
               params.association.latency_s * 1e3,
               params.apply_time_offset ? "estimated and applied" : "estimated, not applied",
               params.drift.correlation_s > 0
                   ? fmt::format("Gauss-Markov {:.0f} s{}", params.drift.correlation_s,
                                 params.takeoff_at_home ? ", takeoff at HOME" : "")
                   : std::string("off (white)"));
  return svc.run();
}

}  // namespace

int main(int argc, char** argv) {
  uavloc::ShutdownSignal shutdown;  // first: blocks SIGINT/SIGTERM in every thread
  CLI::App app{
      "uavloc-localizer: localizes the ground devices (GDs) of the station config from the drone's "
      "UWB ranges.\n"
      "Pairs every RangeSample with the DronePose interpolated at its time (never extrapolated), "
      "keeps all measurements per GD and publishes PositionEstimate (key gd_id + algorithm): "
      "INSUFFICIENT/PROVISIONAL while flying, FINAL/FAILED for every configured GD once "
      "MissionState says the mission is done (after localizer.final_grace_s). "
      "Never reads GroundTruth."};
  uavloc::CommonOptions common;
  uavloc::add_common_options(app, common);
  Options opt;
  std::vector<std::string> names;
  for (const auto& a : loc::algorithms()) names.emplace_back(a.name);
  app.add_option("--algorithms,--algorithm", opt.params.algorithms,
                 algorithm_help() + "\nDefault: localizer.algorithms of the config, else all of "
                                    "them (robust is the most accurate and the dashboard's default "
                                    "--primary)")
      ->delimiter(',')
      ->check(CLI::IsMember(names));
  app.add_option("--range-latency-ms", opt.params.range_latency_ms,
                 "Extra latency subtracted from RangeSample stamps before the pose lookup (the "
                 "gateway already subtracts drone.uwb_latency_ms). Default: "
                 "localizer.range_latency_ms (0)")
      ->check(uavloc::cli::non_negative());
  app.add_option("--shard", opt.shard,
                 "k/N: localize only the GDs whose stable hash (FNV-1a of gd_id) is k mod N, "
                 "0 <= k < N; N localizers with 0/N .. N-1/N cover every GD exactly once")
      ->capture_default_str();
  app.add_flag("--apply-time-offset", opt.params.apply_time_offset,
               "Apply the UWB-to-pose time offset estimated from the data (re-times every "
               "measurement by it; it is always estimated and reported in ServiceHealth as "
               "uwb_offset_us_plus_1e6 = offset_us + 1000000). Also localizer.apply_time_offset");
  app.add_option("--time-scale", opt.params.time_scale,
                 "How many times faster than the station clock the flight runs: 1 in the field, "
                 "X behind uavloc-field-sim --speed X. The GPS drift model's correlation time and "
                 "knot spacing (localizer.drift_*) are in flight seconds and divided by it")
      ->capture_default_str()
      ->check(uavloc::cli::positive());
  app.add_option("--pending-timeout-s", opt.params.pending_timeout_s,
                 "How long a range newer than the drone's newest pose waits for a pose before it "
                 "is rejected (rejected_no_pose)")
      ->check(uavloc::cli::positive())
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  return uavloc::run_main(kKind, [&] { return run(common, opt, shutdown); });
}
