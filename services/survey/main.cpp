// uavloc-survey: the station's truth side. Publishes the surveyed GD positions (GroundTruth, for
// evaluation only) and the mission (MissionState) from the station config, and follows the
// mission's phase from the drones' arming state: PLANNED until a drone arms, FLYING while any
// drone that took off is armed, DONE once every drone that flew has disarmed (ArduPilot disarms
// after landing). Its DronePose reader inherits the stream's deep transient-local history, so a
// survey (re)started late replays the flight and reaches the same phase.
// Each start is a new run of the mission (MissionState.run_id, fresh unless --run-id or
// UAVLOC_RUN_ID fixes it: set it to restart a survey within the same run); poses are admitted only
// from the gateway-mavlink (or replay) writers of this run (admission.hpp).
#include <CLI/CLI.hpp>

#include "uavloc/runtime/cli_checks.hpp"
#include <spdlog/spdlog.h>

#include <map>

#include "uavloc/runtime/admission.hpp"
#include "uavloc/runtime/service.hpp"

namespace {

using namespace uavloc;

const char* phase_name(uavloc_MissionPhase p) {
  switch (p) {
    case uavloc_PHASE_PLANNED: return "planned";
    case uavloc_PHASE_FLYING: return "flying";
    case uavloc_PHASE_DONE: return "done";
  }
  return "?";
}

class Survey {
 public:
  Survey(Service& svc, double altitude_override_m, uint64_t run_id)
      : svc_(svc), truth_(svc.participant()), mission_(svc.participant()), poses_(svc.participant()),
        poses_rc_(poses_.reader.handle()), poses_check_(poses_.reader.handle(), "DronePose", svc.health()),
        run_(svc.health(), svc.config().mission().mission_id(), run_id) {
    auto cfg = svc.config();
    if (altitude_override_m > 0) cfg.mutable_mission()->set_altitude_m(altitude_override_m);
    const auto& m = cfg.mission();
    dds::copy_str(state_.mission_id, m.mission_id());
    state_.phase = uavloc_PHASE_PLANNED;
    state_.stamp_ns = SystemClock::instance().now_ns();
    state_.altitude_m = m.altitude_m();
    state_.gd_height_m = m.gd_height_m();
    state_.speed_mps = m.speed_mps();
    state_.scan_spacing_m = m.scan_spacing_m();
    state_.waypoint_interval_m = m.waypoint_interval_m();
    state_.area_x_min_m = m.area().x_min_m();
    state_.area_x_max_m = m.area().x_max_m();
    state_.area_y_min_m = m.area().y_min_m();
    state_.area_y_max_m = m.area().y_max_m();
    state_.eps_s_m = cfg.error_model().eps_s_m();
    state_.gamma_d_m = config::gamma_d_m(cfg);
    state_.gamma_h_m = config::gamma_h_m(cfg);
    state_.gd_count = static_cast<uint32_t>(cfg.gd_size());
    state_.run_id = run_id;

    for (const auto& g : cfg.gd()) {
      uavloc_GroundTruth t{};
      dds::copy_str(t.gd_id, g.id());
      t.uwb_address = static_cast<uint16_t>(g.uwb_address());
      t.x_m = g.x_m();
      t.y_m = g.y_m();
      t.z_m = config::gd_height_m(cfg, g);
      t.run_id = run_id;
      truth_.writer.write(t);
    }
    svc.health().counter("gds") = static_cast<uint64_t>(cfg.gd_size());
    publish_mission();
    spdlog::info("published {} GDs and mission '{}' run {} (h = {} m)", cfg.gd_size(), m.mission_id(),
                 format_run_id(run_id), m.altitude_m());
    svc.on_readable(poses_rc_.handle(), [this] { on_poses(); });
  }

 private:
  void on_poses() {
    poses_.reader.take([&](const dds::Sample<uavloc_DronePose>& s) {
      if (!s.info.valid_data) return;
      if (!poses_check_.allowed(s.info) || !run_.accept(s.data.run_id, "DronePose")) return;
      ++svc_.health().counter("poses");
      auto& d = drones_[s.data.drone_id];
      if (s.data.armed) d.flew = true;
      d.armed = s.data.armed;
    }, poses_rc_.handle());
    bool any_armed = false, any_flew = false;
    for (const auto& [id, d] : drones_) {
      any_armed |= d.armed;
      any_flew |= d.flew;
    }
    const auto phase = any_armed ? uavloc_PHASE_FLYING : (any_flew ? uavloc_PHASE_DONE : uavloc_PHASE_PLANNED);
    // The phase only moves forward: a drone re-arming after DONE is a new mission, not this one.
    if (phase > state_.phase) {
      state_.phase = phase;
      state_.stamp_ns = SystemClock::instance().now_ns();
      publish_mission();
      spdlog::info("mission '{}' {}", state_.mission_id, phase_name(phase));
    }
  }

  void publish_mission() { mission_.writer.write(state_); }

  struct DroneState {
    bool armed = false;
    bool flew = false;
  };

  Service& svc_;
  dds::Publication<uavloc_GroundTruth> truth_;
  dds::Publication<uavloc_MissionState> mission_;
  dds::Subscription<uavloc_DronePose> poses_;
  dds::ReadCondition poses_rc_;
  WriterCheck poses_check_;
  RunScope run_;
  uavloc_MissionState state_{};
  std::map<std::string, DroneState> drones_;
};

}  // namespace

int main(int argc, char** argv) {
  ShutdownSignal shutdown;
  CLI::App app{
      "uavloc-survey: publishes the surveyed GD positions (GroundTruth) and the mission (MissionState)\n"
      "from the station config, and the mission phase from the drones' arming state."};
  CommonOptions common;
  double altitude_m = 0;
  add_common_options(app, common);
  app.add_option("--altitude", altitude_m, "Flight altitude h above the GDs in metres (default: config)")
      ->check(uavloc::cli::positive());
  CLI11_PARSE(app, argc, argv);
  setup_logging(common.log_level, "survey");
  return run_main("survey", [&] {
    const auto cfg = config::load(common.config_path);
    Service svc("survey", common, cfg, shutdown);
    const auto fixed = configured_run_id(common);
    Survey survey(svc, altitude_m, fixed ? *fixed : new_run_id());
    return svc.run();
  });
}
