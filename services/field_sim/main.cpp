// uavloc-field-sim: a simulated field that speaks the REAL wire protocols, so the gateways run
// unchanged: MAVLink v2 over UDP like an ArduPilot copter, and a DWM1001 tag's PANS shell (`lec`
// streaming) over a pseudo-terminal. It flies the configured mission (the paper's vertical scans)
// with the paper's error model, each source switchable (sim/sim_config.hpp, config `simulation`):
// UWB instrumental error (truncated Gaussian within eps_s), GPS rolling error and barometric
// altitude error (Gauss-Markov within gamma_d / gamma_h 95 % of the time, or white noise), the A2G
// link (LoS probability by elevation and environment, NLoS bias, 60 / 35 m ranges, dropouts), the
// PANS tag (at most 4 anchors per epoch, epoch rate, UART latency) and MAVLink link loss; and the
// mismatch suite's error classes (issue 12: GPS random walk + bias, steps, white/Gauss-Markov
// mixture; per-GD UWB range offsets and a range scale error; a launch point away from HOME, ground
// dwell before takeoff and after landing, the autopilot's HOME at the launch point). The true
// trajectory goes out on DDS topic DroneTruth (evaluation only). Several drones split the area,
// one process per drone (--drones N --drone-index I). --static-experiment runs the paper's static
// pole experiments instead (no network) and prints the Fig. 8 table.
//
// Determinism: the simulation runs on its own flight clock; poses, PANS epochs and line emissions
// are events at fixed flight times, and every random number is drawn from per-source streams of
// the seed in event order. Wall-clock pacing (--speed) only decides when an event is sent, so the
// sent data are the same for a seed at any speed.
#include <CLI/CLI.hpp>

#include "uavloc/runtime/cli_checks.hpp"
#include <spdlog/spdlog.h>

#include <poll.h>

#include <cmath>
#include <cstdio>
#include <deque>
#include <map>
#include <optional>
#include <thread>

#include "uavloc/mavlink/udp.hpp"
#include "uavloc/mavlink/url.hpp"
#include "uavloc/sim/autopilot.hpp"
#include "uavloc/sim/flight.hpp"
#include "uavloc/sim/mission_path.hpp"
#include "uavloc/sim/noise.hpp"
#include "uavloc/sim/sim_config.hpp"
#include "uavloc/sim/static_experiment.hpp"
#include "uwb_tag.hpp"
#include "uavloc/runtime/admission.hpp"
#include "uavloc/runtime/service.hpp"

namespace {

using namespace uavloc;
using steady = std::chrono::steady_clock;

struct Options {
  CommonOptions common;
  uint64_t seed = 1;
  double speed = 1.0;
  std::string mavlink_url;
  std::string signing_key_file;  // MAVLink 2 signing of the autopilot's frames; empty: unsigned
  std::string uwb_link;
  std::string uwb_mode = "auto";  // the interface the UWB gateway is expected to read the tag by
  double altitude_m = 0;  // 0: from config
  double start_timeout_s = 60;
  bool no_noise = false;
  // Simulation overrides of the config's `simulation` settings (unset: config / paper default).
  std::optional<std::string> noise, environment;
  bool no_uwb_error = false, no_gps_error = false, no_baro_error = false;
  std::optional<double> gps_tau_s, baro_tau_s, nlos_bias_m, dropout, epoch_hz, uart_latency_ms;
  std::optional<double> link_loss_start_s, link_loss_duration_s;
  std::optional<unsigned> pans_max_anchors, drones;
  // The mismatch suite (config simulation fields 16-26).
  std::optional<double> gps_walk, gps_bias, gps_step, gps_white_fraction, anchor_bias, range_scale;
  std::optional<unsigned> gps_steps;
  std::optional<double> launch_east, launch_north, ground_dwell;
  bool autopilot_home_at_launch = false;
  unsigned drone_index = 0;
  std::string drone;  // empty: drone_id_of(config, drone_index)
  bool static_experiment = false;
  std::vector<double> static_d_m{2, 5, 10, 15, 20, 25, 30, 40};
  int static_samples = 1000;
};

// The config's settings with the command line's overrides applied.
sim::SimSettings make_settings(const Options& o, const config::StationConfig& cfg) {
  auto s = sim::settings_from_config(cfg, o.altitude_m);
  if (o.noise) s.errors.mode = sim::parse_noise_mode(*o.noise);
  if (o.no_noise) s.errors.mode = sim::NoiseMode::kNone;
  if (o.no_uwb_error) s.errors.uwb = false;
  if (o.no_gps_error) s.errors.gps = false;
  if (o.no_baro_error) s.errors.baro = false;
  if (o.gps_tau_s) s.errors.gps_tau_s = *o.gps_tau_s;
  if (o.baro_tau_s) s.errors.baro_tau_s = *o.baro_tau_s;
  if (o.environment) s.link.environment = sim::parse_environment(*o.environment);
  if (o.nlos_bias_m) s.link.nlos_bias_m = *o.nlos_bias_m;
  if (o.dropout) s.link.dropout_probability = *o.dropout;
  if (o.pans_max_anchors) s.pans.max_anchors = *o.pans_max_anchors;
  if (o.epoch_hz) s.pans.epoch_hz = *o.epoch_hz;
  if (o.uart_latency_ms) s.pans.uart_latency_ms = *o.uart_latency_ms;
  if (o.link_loss_start_s) s.link_loss_start_s = *o.link_loss_start_s;
  if (o.link_loss_duration_s) s.link_loss_duration_s = *o.link_loss_duration_s;
  if (o.drones) s.drones = *o.drones;
  if (o.gps_walk) s.errors.gps_walk_m_per_sqrt_s = *o.gps_walk;
  if (o.gps_bias) s.errors.gps_bias_m = *o.gps_bias;
  if (o.gps_steps) s.errors.gps_steps = *o.gps_steps;
  if (o.gps_step) s.errors.gps_step_m = *o.gps_step;
  if (o.gps_white_fraction) s.errors.gps_white_fraction = *o.gps_white_fraction;
  if (o.anchor_bias) s.link.anchor_bias_m = *o.anchor_bias;
  if (o.range_scale) s.link.range_scale = *o.range_scale;
  if (o.launch_east) s.path.home_xy.x() = *o.launch_east;
  if (o.launch_north) s.path.home_xy.y() = *o.launch_north;
  if (o.ground_dwell) s.ground_dwell_s = *o.ground_dwell;
  if (o.autopilot_home_at_launch) s.autopilot_home_at_launch = true;
  sim::validate(s);
  if (o.drone_index >= s.drones) {
    throw std::invalid_argument("--drone-index " + std::to_string(o.drone_index) + " must be below --drones " +
                                std::to_string(s.drones));
  }
  sim::sync_link(s);
  return s;
}

// The simulated drone's id: the config's drone at that index, else "drone<I+1>".
std::string drone_id_of(const config::StationConfig& cfg, unsigned index) {
  return static_cast<int>(index) < cfg.drone_size() ? cfg.drone(static_cast<int>(index)).id()
                                                    : "drone" + std::to_string(index + 1);
}

// Where the simulated autopilot sends: the gateway's udpin address as seen from here (drones
// beyond the config's list: the first drone's port + index).
std::string default_mavlink_url(const config::StationConfig& cfg, unsigned index) {
  const bool listed = static_cast<int>(index) < cfg.drone_size();
  const config::Drone& d = cfg.drone(listed ? static_cast<int>(index) : 0);
  const auto e = mav::parse_url(d.mavlink_url());
  if (e.transport != mav::Transport::kUdpIn) {
    throw std::runtime_error("config drone.mavlink_url " + d.mavlink_url() +
                             " is not udpin://; pass --mavlink-url udpout://HOST:PORT");
  }
  const int port = e.port + (listed ? 0 : static_cast<int>(index));
  return "udpout://" + (e.host == "0.0.0.0" ? std::string("127.0.0.1") : e.host) + ":" + std::to_string(port);
}

struct Gd {
  std::string id;
  uint16_t address;
  Eigen::Vector3d pos;
  uint64_t ranges = 0;
};

std::shared_ptr<mav::Signing> make_signing(const Options& o) {
  if (o.signing_key_file.empty()) return nullptr;
  auto s = std::make_shared<mav::Signing>(mav::load_signing_key(o.signing_key_file), 0, false,
                                          SystemClock::instance().now_ns());
  spdlog::info("MAVLink signing: key from {}, link id 0", o.signing_key_file);
  return s;
}

class FieldSim {
 public:
  FieldSim(const Options& o, const config::StationConfig& cfg, ShutdownSignal& shutdown)
      : o_(o),
        cfg_(cfg),
        shutdown_(shutdown),
        mission_(cfg.mission()),
        set_(make_settings(o, cfg)),
        h_(set_.h_m),
        drone_id_(o.drone.empty() ? drone_id_of(cfg, o.drone_index) : o.drone),
        path_(sim::split_area(set_.path, static_cast<int>(set_.drones), static_cast<int>(o.drone_index))),
        home_(geo::Geodetic{cfg.home().lat_deg(), cfg.home().lon_deg(), cfg.home().alt_m()}),
        // The config's HOME exactly as configured unless the autopilot reports the launch point.
        reported_home_(set_.autopilot_home_at_launch ? home_.to_geodetic(sim::autopilot_home_enu(set_))
                                                     : home_.home()),
        tag_(o.uwb_link.empty() ? "/tmp/uavloc-uwb-" + drone_id_ : o.uwb_link,
             sim::parse_tag_interface(o.uwb_mode).value_or(sim::TagInterface::kAuto)),
        ap_(static_cast<uint8_t>(o.drone_index + 1), MAV_COMP_ID_AUTOPILOT1, make_signing(o)),
        svc_("field-sim", o.common, cfg, shutdown),
        run_(svc_.participant(), svc_.health(), cfg.mission().mission_id(), configured_run_id(o.common)),
        truth_(svc_.participant(), run_) {
    // One timebase for time_boot_ms (boot_, set after svc_ was built) and TIMESYNC's tc1: the
    // autopilot's own boot stamp predates the DDS participant by its creation time (~10 ms),
    // which shifted every pose stamp mapped through TIMESYNC by as much.
    ap_.set_boot_clock([this] {
      return std::chrono::duration_cast<std::chrono::nanoseconds>(steady::now() - boot_).count();
    });
    eps_s_ = set_.errors.eff_eps_s();
    gamma_d_ = set_.errors.eff_gamma_d();
    gamma_h_ = set_.errors.eff_gamma_h();
    for (const auto& g : cfg.gd()) {
      gds_.push_back(Gd{g.id(), static_cast<uint16_t>(g.uwb_address()),
                        Eigen::Vector3d(g.x_m(), g.y_m(), config::gd_height_m(cfg, g)), 0});
    }
    const auto url =
        mav::parse_url(o.mavlink_url.empty() ? default_mavlink_url(cfg, o.drone_index) : o.mavlink_url);
    if (url.transport != mav::Transport::kUdpOut) throw std::runtime_error("--mavlink-url must be udpout://HOST:PORT");
    sock_.bind("0.0.0.0", 0);  // any source address: the gateway may be on another host or container
    sock_.set_peer(url.host, url.port);
    spdlog::info("field-sim {} (sysid {}, {} of {}): MAVLink to {}, UWB tag at {}, h = {} m, seed {}, speed x{}",
                 drone_id_, o.drone_index + 1, o.drone_index + 1, set_.drones, url.str(), tag_.link_path(), h_,
                 o.seed, o.speed);
    spdlog::info("errors ({} noise): eps_s = {} m, gamma_d = {:.2f} m (tau {} s), gamma_h = {:.2f} m (tau {} s); "
                 "link: {}, NLoS bias mean {} m, LoS <= {} m, NLoS <= {} m, dropout {}; PANS: <= {} anchors, "
                 "{} Hz, UART latency {} ms; MAVLink loss {} s from t = {} s",
                 sim::to_string(set_.errors.mode), eps_s_, gamma_d_, set_.errors.gps_tau_s, gamma_h_,
                 set_.errors.baro_tau_s, sim::to_string(set_.link.environment), set_.link.nlos_bias_m,
                 set_.link.los_range_m, set_.link.nlos_range_m, set_.link.dropout_probability,
                 set_.pans.max_anchors, set_.pans.epoch_hz, set_.pans.uart_latency_ms, set_.link_loss_duration_s,
                 set_.link_loss_start_s);
    spdlog::info("mission path: {} scans (x {} .. {} m), {:.0f} m, {:.0f} s of flight ({:.0f} s wall)",
                 path_.scan_xs().size(), path_.scan_xs().front(), path_.scan_xs().back(), path_.length_m(),
                 duration_s(), duration_s() / o.speed);
    const auto& er = set_.errors;
    if (er.mode == sim::NoiseMode::kRandomWalk) {
      spdlog::info("GPS random walk {:.4f} m/sqrt(s) per axis plus a constant bias of {:.2f} m",
                   er.eff_walk_m_per_sqrt_s(), er.eff_gps_bias_m());
    } else if (er.mode == sim::NoiseMode::kSteps) {
      spdlog::info("GPS steps: {} jump(s) of up to {} m in flight on top of the Gauss-Markov drift", er.gps_steps,
                   er.gps_step_m);
    } else if (er.mode == sim::NoiseMode::kMixture) {
      spdlog::info("GPS mixture: {:.0f} % of the variance white, the rest Gauss-Markov", 100 * er.gps_white_fraction);
    }
    if (set_.link.anchor_bias_m > 0 || set_.link.range_scale != 0) {
      spdlog::info("UWB systematic errors: per-GD offsets within +-{} m, range scale {}", set_.link.anchor_bias_m,
                   set_.link.range_scale);
    }
    const Eigen::Vector3d launch = sim::launch_point(set_);
    if (launch.norm() > 0 || set_.ground_dwell_s > 0 || set_.autopilot_home_at_launch) {
      spdlog::info("launch point ({:.1f}, {:.1f}) m from HOME, {} s on the ground before takeoff and after landing; "
                   "autopilot HOME: {}",
                   launch.x(), launch.y(), set_.ground_dwell_s,
                   set_.autopilot_home_at_launch ? "the launch point" : "the config's");
    }
  }

  int run() {
    if (!wait_for_ground_station()) return EXIT_FAILURE;
    fly();
    if (shutdown_.requested()) return EXIT_SUCCESS;
    landed();
    spdlog::info("mission complete: {} poses ({} withheld by MAVLink link loss), {} UWB epochs, {} ranges "
                 "({} NLoS; lost: {} dropouts, {} out of range)",
                 poses_, poses_lost_, epochs_, ranges_, nlos_, dropouts_, out_of_range_);
    for (const auto& g : gds_) spdlog::info("  {}: {} ranges", g.id, g.ranges);
    return EXIT_SUCCESS;
  }

 private:
  uint32_t boot_ms() const { return boot_ms_at(steady::now()); }
  // Rounded, not truncated: a truncated time_boot_ms puts every pose up to 1 ms (0.5 on average)
  // before its measurement.
  uint32_t boot_ms_at(steady::time_point t) const {
    return static_cast<uint32_t>(std::llround(std::chrono::duration<double, std::milli>(t - boot_).count()));
  }

  // Sleeps until `due` while answering the tag's TLV polls and the ground station's MAVLink
  // (TIMESYNC) as they come: a module answers dwm_loc_get within a millisecond and an autopilot
  // TIMESYNC as promptly, not at the next simulated event (a late TIMESYNC answer skews the
  // gateway's boot-time offset, and every pose stamp with it, by up to half its delay).
  void wait_serving_links(steady::time_point due) {
    for (auto now = steady::now(); now < due; now = steady::now()) {
      const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(due - now);
      const timespec ts{static_cast<time_t>(left.count() / 1'000'000'000),
                        static_cast<long>(left.count() % 1'000'000'000)};
      pollfd p[2] = {{tag_.master_fd(), POLLIN, 0}, {sock_.fd(), POLLIN, 0}};
      if (::ppoll(p, 2, &ts, nullptr) > 0) {
        if (p[0].revents & POLLIN) tag_.poll_input();
        if (p[1].revents & POLLIN) service_links(std::chrono::milliseconds(0));
        // A hang-up without data: nothing to serve until due.
        if (((p[0].revents | p[1].revents) & POLLIN) == 0) std::this_thread::sleep_until(due);
      }
    }
  }

  void send(const sim::SimAutopilot::Frame& f) {
    if (mavlink_silent_) return;  // the simulated MAVLink link loss: nothing goes out
    sock_.send(f.data(), f.size());
  }

  void service_links(std::chrono::milliseconds wait) {
    tag_.poll_input();
    uint8_t buf[2048];
    const auto deadline = steady::now() + wait;
    do {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - steady::now());
      const size_t n = sock_.recv(buf, sizeof buf, std::max(left, std::chrono::milliseconds(0)), false);
      if (n > 0) {
        for (const auto& reply : ap_.receive(buf, n)) send(reply);
      }
    } while (steady::now() < deadline);
    tag_.poll_input();
  }

  // ms: the position's time since boot (its measurement time, as an autopilot stamps it).
  void send_position(const Eigen::Vector3d& reported, const Eigen::Vector3d& vel, uint32_t ms) {
    const geo::Geodetic g = home_.to_geodetic(reported);
    send(ap_.gps_raw(uint64_t{ms} * 1000, g, GPS_FIX_TYPE_3D_FIX, std::max(gamma_d_, 0.01), std::max(gamma_h_, 0.01)));
    send(ap_.global_position(ms, g, reported.z(), vel));
    ++poses_;
  }

  void heartbeat_if_due(bool armed) {
    if (steady::now() < next_heartbeat_) return;
    send(ap_.heartbeat(armed));
    send(ap_.home_position(reported_home_));
    send(ap_.system_time(boot_ms()));  // as ArduPilot streams it once asked (SET_MESSAGE_INTERVAL)
    next_heartbeat_ = steady::now() + std::chrono::seconds(1);
  }

  // On the ground at the launch point (HOME unless simulation.launch_*), disarmed, until the
  // ground station (MAVLink heartbeats) and the UWB gateway (which enters the shell and starts
  // `lec`) are both there.
  bool wait_for_ground_station() {
    const auto deadline = steady::now() + std::chrono::duration<double>(o_.start_timeout_s);
    spdlog::info("waiting for the MAVLink ground station and the UWB reader (lec) ...");
    // The drone's GPS is as wrong on the ground as in the air: it reports the launch point plus the
    // flight's first error (held while waiting), never the exact point.
    const Eigen::Vector3d ground_error = first_pose_error();
    while (!shutdown_.requested()) {
      heartbeat_if_due(false);
      send_position(path_.at(0) + ground_error, Eigen::Vector3d::Zero(), boot_ms());
      service_links(std::chrono::milliseconds(200));
      if (ap_.gcs_seen() && tag_.streaming()) {
        spdlog::info("ground station heard, UWB streaming: taking off");
        return true;
      }
      if (steady::now() > deadline) {
        spdlog::error("no {} within {} s; is the {} running?",
                      !ap_.gcs_seen() ? "MAVLink ground-station heartbeat" : "lec command on the UWB tag",
                      o_.start_timeout_s, !ap_.gcs_seen() ? "MAVLink gateway" : "UWB gateway");
        return false;
      }
    }
    return false;
  }

  double duration_s() const {
    return sim::PathTimeline(path_, set_.speed_mps, set_.climb_rate_mps).duration_s() + 2 * set_.ground_dwell_s;
  }

  void publish_truth(const sim::FlightEvent& e) {
    uavloc_DroneTruth t{};
    dds::copy_str(t.drone_id, drone_id_);
    t.stamp_ns = SystemClock::instance().now_ns();
    t.x_m = e.truth.x();
    t.y_m = e.truth.y();
    t.z_m = e.truth.z();
    t.rolling_x_m = e.error.x();
    t.rolling_y_m = e.error.y();
    t.altitude_err_m = e.error.z();
    t.seq = truth_seq_++;
    run_.poll();  // the flight loop is this thread's: follow the mission run here
    truth_.write(t);
  }

  // due: the event's flight time on the wall clock (it may be sent later when the host is busy;
  // the pose keeps its measurement time).
  void pose_event(const sim::FlightEvent& e, steady::time_point due) {
    publish_truth(e);
    if (e.mavlink_lost != mavlink_silent_) {
      mavlink_silent_ = e.mavlink_lost;
      spdlog::warn("MAVLink link {} at flight time {:.1f} s", mavlink_silent_ ? "lost" : "back", e.t_s);
    }
    last_error_ = e.error;
    if (mavlink_silent_) return;
    heartbeat_if_due(true);
    send_position(e.truth + e.error, e.vel_enu_mps, boot_ms_at(due));
  }

  std::vector<sim::FlightGd> flight_gds() const {
    std::vector<sim::FlightGd> gds;
    for (const auto& g : gds_) gds.push_back({g.id, g.address, g.pos});
    return gds;
  }
  // The position error of the flight's first pose (the flight is a function of its seed: a second
  // one gives the same first pose).
  Eigen::Vector3d first_pose_error() const {
    sim::Flight probe(set_, path_, flight_gds(), o_.seed, o_.drone_index);
    while (const auto e = probe.next())
      if (e->kind == sim::FlightEvent::Kind::kPose) return e->error;
    return Eigen::Vector3d::Zero();
  }

  // The flight's events (sim::Flight: poses, PANS lines after the UART latency), each sent when
  // the wall clock reaches its flight time / speed.
  void fly() {
    sim::Flight flight(set_, path_, flight_gds(), o_.seed, o_.drone_index);
    svc_.health().set_state(uavloc_SERVICE_RUNNING);
    // On a whole millisecond of boot time: at speeds that make the event spacing whole
    // milliseconds (x4: 25 ms), time_boot_ms is then exact.
    const auto start = boot_ + std::chrono::milliseconds(
                                   std::chrono::duration_cast<std::chrono::milliseconds>(steady::now() - boot_).count() + 1);
    auto next_health = steady::now();
    while (!shutdown_.requested()) {
      const auto e = flight.next();
      if (!e) break;
      const auto due = start + std::chrono::duration_cast<steady::duration>(
                                   std::chrono::duration<double>(e->t_s / o_.speed));
      wait_serving_links(due);
      if (e->kind == sim::FlightEvent::Kind::kPose) {
        pose_event(*e, due);
      } else {
        tag_.emit_epoch(e->ranges);
      }
      service_links(std::chrono::milliseconds(0));
      if (steady::now() >= next_health) {
        const auto& st = flight.stats();
        svc_.health().counter("poses") = st.poses;
        svc_.health().counter("poses_withheld") = st.poses_lost;
        svc_.health().counter("uwb_epochs") = st.epochs;
        svc_.health().counter("ranges") = st.ranges;
        svc_.health().counter("nlos_ranges") = st.nlos;
        svc_.publish_health();
        next_health = steady::now() + std::chrono::seconds(1);
      }
    }
    const auto& st = flight.stats();
    poses_lost_ = st.poses_lost;
    epochs_ = st.epochs;
    ranges_ = st.ranges;
    nlos_ = st.nlos;
    dropouts_ = st.dropouts;
    out_of_range_ = st.out_of_range;
    for (size_t i = 0; i < gds_.size(); ++i) gds_[i].ranges = st.ranges_per_gd[i];
  }

  // Landed at the launch point: disarm, as ArduPilot does after landing; keep the link up a moment
  // so the ground station sees it.
  void landed() {
    spdlog::info("landed at the launch point, disarming");
    next_heartbeat_ = steady::now();
    const auto until = steady::now() + std::chrono::seconds(2);
    while (steady::now() < until && !shutdown_.requested()) {
      heartbeat_if_due(false);
      send_position(path_.at(path_.length_m()) + last_error_, Eigen::Vector3d::Zero(), boot_ms());
      service_links(std::chrono::milliseconds(200));
    }
  }

  Options o_;
  config::StationConfig cfg_;
  ShutdownSignal& shutdown_;
  config::Mission mission_;
  sim::SimSettings set_;
  double h_;
  std::string drone_id_;
  sim::MissionPath path_;
  geo::EnuFrame home_;
  geo::Geodetic reported_home_;  // HOME_POSITION: the config's HOME, or the launch point
  sim::ShellTag tag_;
  net::UdpSocket sock_;
  sim::SimAutopilot ap_;
  Service svc_;  // participant and ServiceHealth; the loop here is the flight, not svc_.run()
  RunFollower run_;                            // the mission run stamped on DroneTruth
  RunStampedWriter<uavloc_DroneTruth> truth_;
  uint32_t truth_seq_ = 0;
  bool mavlink_silent_ = false;
  Eigen::Vector3d last_error_ = Eigen::Vector3d::Zero();  // the last pose's position error
  std::vector<Gd> gds_;
  double eps_s_ = 0, gamma_d_ = 0, gamma_h_ = 0;
  steady::time_point boot_ = steady::now();
  steady::time_point next_heartbeat_ = steady::now();
  uint64_t poses_ = 0, epochs_ = 0, ranges_ = 0;
  uint64_t poses_lost_ = 0, nlos_ = 0, dropouts_ = 0, out_of_range_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  ShutdownSignal shutdown;
  CLI::App app{
      "uavloc-field-sim: a simulated drone and UWB tag over the real wire protocols.\n"
      "Sends MAVLink v2 (HEARTBEAT, GLOBAL_POSITION_INT, GPS_RAW_INT, HOME_POSITION) over UDP to the MAVLink\n"
      "gateway and DWM1001 `lec` lines over a pseudo-terminal to the UWB gateway, flying the config's mission\n"
      "with the paper's error model. Takes off once both gateways are connected; exits after landing.\n"
      "Every error source is switchable (flags below, or the config's `simulation` block); the true trajectory\n"
      "and its error parts go out on DDS topic DroneTruth (evaluation only). Several drones: one process each,\n"
      "--drones N --drone-index I. --static-experiment prints the paper's Fig. 8 table and exits."};
  Options o;
  add_common_options(app, o.common);
  app.add_option("--seed", o.seed, "Random seed of the error model")
      ->check(uavloc::cli::non_negative())
      ->capture_default_str();
  app.add_option("--speed", o.speed, "Time acceleration (2 = twice real time)")
      ->check(uavloc::cli::range(0.01, 100))
      ->capture_default_str();
  app.add_option("--mavlink-url", o.mavlink_url,
                 "Where the autopilot sends: udpout://HOST:PORT (default: the config's gateway udpin address)");
  app.add_option("--signing-key", o.signing_key_file,
                 "MAVLink 2 signing: the autopilot signs its frames with this 32-byte key file (32 raw bytes or 64 "
                 "hex digits) and verifies the gateway's signed frames (default: unsigned)");
  app.add_option("--uwb-link", o.uwb_link,
                 "Path of the symlink to the tag's pseudo-terminal (default /tmp/uavloc-uwb-<drone>)");
  app.add_option("--uwb-mode", o.uwb_mode,
                 "How the UWB gateway must read the simulated tag before take-off: 'tlv' (dwm_loc_get "
                 "polled), 'shell' (lec streaming) or 'auto' (either). The tag answers both, as PANS does")
      ->check(CLI::IsMember({"auto", "tlv", "shell"}))
      ->capture_default_str();
  app.add_option("--altitude", o.altitude_m, "Flight altitude h above the GDs in metres (default: config)")
      ->check(uavloc::cli::positive());
  app.add_option("--start-timeout", o.start_timeout_s, "Seconds to wait for both gateways before giving up")
      ->check(uavloc::cli::positive())
      ->capture_default_str();
  app.add_flag("--no-noise", o.no_noise, "Exact measurements (eps_s = gamma_d = gamma_h = 0; same as --noise none)");
  // Error sources (defaults: the config's `simulation` settings, else the paper's).
  app.add_option("--noise", o.noise,
                 "Error processes: paper (Gauss-Markov GPS/baro, truncated UWB), white (independent Gaussians "
                 "per sample, for Cramer-Rao comparisons), none; the mismatch suite's GPS classes: random-walk "
                 "(walk + constant bias), steps (Gauss-Markov + jumps), mixture (white + Gauss-Markov)")
      ->check(CLI::IsMember({"paper", "white", "none", "random-walk", "random_walk", "steps", "mixture"}));
  app.add_flag("--no-uwb-error", o.no_uwb_error, "Switch off the UWB instrumental error");
  app.add_flag("--no-gps-error", o.no_gps_error, "Switch off the GPS rolling error");
  app.add_flag("--no-baro-error", o.no_baro_error, "Switch off the barometric altitude error");
  app.add_option("--gps-tau", o.gps_tau_s, "GPS Gauss-Markov correlation time in s (default 30)")
      ->check(uavloc::cli::positive());
  app.add_option("--baro-tau", o.baro_tau_s, "Barometer Gauss-Markov correlation time in s (default 10)")
      ->check(uavloc::cli::positive());
  app.add_option("--environment", o.environment,
                 "A2G environment for P(LoS): open (always LoS), sub-urban (default), urban, dense, high-rise")
      ->check(CLI::IsMember({"open", "sub-urban", "suburban", "urban", "dense", "high-rise", "highrise"}));
  app.add_option("--nlos-bias", o.nlos_bias_m, "Mean of the exponential NLoS range bias in m (default 0.3)")
      ->check(uavloc::cli::non_negative());
  app.add_option("--dropout", o.dropout, "Probability that a range is lost (default 0)")->check(uavloc::cli::range(0, 1.0));
  app.add_option("--pans-max-anchors", o.pans_max_anchors, "Anchors ranged per PANS epoch (default 4)")
      ->check(uavloc::cli::range(1, 16));
  app.add_option("--epoch-hz", o.epoch_hz, "PANS epoch rate in Hz (default 10)")->check(uavloc::cli::range(0.1, 100));
  app.add_option("--uart-latency-ms", o.uart_latency_ms, "Delay of each epoch's line on the UART (default 0)")
      ->check(uavloc::cli::non_negative());
  app.add_option("--link-loss-start", o.link_loss_start_s, "MAVLink goes silent at this flight time in s")
      ->check(uavloc::cli::non_negative());
  app.add_option("--link-loss-duration", o.link_loss_duration_s, "... for this many seconds (default 0: never)")
      ->check(uavloc::cli::non_negative());
  app.add_option("--drones", o.drones, "Drones splitting the area's scans, one process each (default 1)")
      ->check(uavloc::cli::range(1, 16));
  // The mismatch suite (issue 12; config simulation fields 16-26, which document them).
  app.add_option("--gps-walk", o.gps_walk,
                 "random-walk: per-axis sigma after t s = this x sqrt(t), m/sqrt(s) (default: from gamma_d)")
      ->check(uavloc::cli::non_negative());
  app.add_option("--gps-bias", o.gps_bias, "random-walk: constant bias magnitude in m (default gamma_d / 2)")
      ->check(uavloc::cli::non_negative());
  app.add_option("--gps-steps", o.gps_steps, "steps: number of jumps in flight (default 1)");
  app.add_option("--gps-step", o.gps_step, "steps: largest jump in m (default 1)")->check(uavloc::cli::non_negative());
  app.add_option("--gps-white-fraction", o.gps_white_fraction, "mixture: white share of the GPS variance (0.5)")
      ->check(uavloc::cli::range(0, 1.0));
  app.add_option("--anchor-bias", o.anchor_bias, "Per-GD constant range offset, uniform within +- this (m)")
      ->check(uavloc::cli::non_negative());
  app.add_option("--range-scale", o.range_scale, "Range scale error: measured = true x (1 + this) + ...");
  app.add_option("--launch-east", o.launch_east, "Launch point east of HOME in m (default 0)");
  app.add_option("--launch-north", o.launch_north, "Launch point north of HOME in m (default 0)");
  app.add_option("--ground-dwell", o.ground_dwell, "Seconds on the ground before takeoff and after landing")
      ->check(uavloc::cli::non_negative());
  app.add_flag("--autopilot-home-at-launch", o.autopilot_home_at_launch,
               "The autopilot's HOME_POSITION is the launch point (default: the config's HOME)");
  app.add_option("--drone-index", o.drone_index,
                 "Which drone this process flies, 0-based: its id (config drone or drone<I+1>), sysid I+1, "
                 "MAVLink port (config's + I) and share of the scans")
      ->capture_default_str();
  app.add_option("--drone", o.drone, "Drone id in DroneTruth (default: the config's drone at --drone-index, else "
                                     "drone<I+1>)");
  app.add_flag("--static-experiment", o.static_experiment,
               "Run the paper's static pole experiments (Fig. 8) at --altitude and print the table; no network");
  app.add_option("--static-d", o.static_d_m, "Ground distances d of the static experiment in m")
      ->check(uavloc::cli::positive())
      ->capture_default_str();
  app.add_option("--static-samples", o.static_samples, "Slant measurements per static point")
      ->check(uavloc::cli::range(1, 10000000))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  setup_logging(o.common.log_level, "field-sim");
  return run_main("field-sim", [&] {
    const auto cfg = config::load(o.common.config_path);
    if (o.static_experiment) {
      const auto set = make_settings(o, cfg);
      const auto pts = sim::run_static_experiment(set.h_m, o.static_d_m, set.errors, o.static_samples, o.seed);
      std::fputs(sim::format_static_table(pts).c_str(), stdout);
      return EXIT_SUCCESS;
    }
    FieldSim sim(o, cfg, shutdown);
    return sim.run();
  });
}
