// uavloc-field-sim: a simulated field that speaks the REAL wire protocols, so the gateways run
// unchanged: MAVLink v2 over UDP like an ArduPilot copter, and a DWM1001 tag's PANS shell (`lec`
// streaming) over a pseudo-terminal. It flies the configured mission (the paper's vertical scans)
// with the paper's error model: UWB instrumental error (truncated Gaussian within eps_s), GPS
// rolling error and barometric altitude error (Gauss-Markov within gamma_d / gamma_h 95 % of the
// time). Deterministic for a seed (up to the OS's scheduling of the wall-clock pacing).
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <map>
#include <thread>

#include "uavloc/mavlink/udp.hpp"
#include "uavloc/mavlink/url.hpp"
#include "uavloc/sim/autopilot.hpp"
#include "uavloc/sim/mission_path.hpp"
#include "uavloc/sim/noise.hpp"
#include "uwb_tag.hpp"
#include "uavloc/runtime/service.hpp"

namespace {

using namespace uavloc;
using steady = std::chrono::steady_clock;

struct Options {
  CommonOptions common;
  uint64_t seed = 1;
  double speed = 1.0;
  std::string mavlink_url;
  std::string uwb_link;
  double altitude_m = 0;  // 0: from config
  double start_timeout_s = 60;
  bool no_noise = false;
};

// Where the simulated autopilot sends: the gateway's udpin address as seen from here.
std::string default_mavlink_url(const config::Drone& d) {
  const auto e = mav::parse_url(d.mavlink_url());
  if (e.transport != mav::Transport::kUdpIn) {
    throw std::runtime_error("config drone.mavlink_url " + d.mavlink_url() +
                             " is not udpin://; pass --mavlink-url udpout://HOST:PORT");
  }
  return "udpout://" + (e.host == "0.0.0.0" ? std::string("127.0.0.1") : e.host) + ":" + std::to_string(e.port);
}

struct Gd {
  std::string id;
  uint16_t address;
  Eigen::Vector3d pos;
  uint64_t ranges = 0;
};

class FieldSim {
 public:
  FieldSim(const Options& o, const config::StationConfig& cfg, ShutdownSignal& shutdown)
      : o_(o),
        cfg_(cfg),
        shutdown_(shutdown),
        mission_(cfg.mission()),
        h_(o.altitude_m > 0 ? o.altitude_m : mission_.altitude_m()),
        path_(sim::PathParams{mission_.area().x_min_m(), mission_.area().x_max_m(), mission_.area().y_min_m(),
                              mission_.area().y_max_m(), mission_.scan_spacing_m(), h_, mission_.gd_height_m(),
                              Eigen::Vector2d::Zero()}),
        home_(geo::Geodetic{cfg.home().lat_deg(), cfg.home().lon_deg(), cfg.home().alt_m()}),
        rng_(o.seed),
        tag_(o.uwb_link.empty() ? "/tmp/uavloc-uwb-" + cfg.drone(0).id() : o.uwb_link) {
    auto c = cfg;
    c.mutable_mission()->set_altitude_m(h_);  // the paper's gammas follow the flown altitude
    eps_s_ = o.no_noise ? 0 : cfg.error_model().eps_s_m();
    gamma_d_ = o.no_noise ? 0 : config::gamma_d_m(c);
    gamma_h_ = o.no_noise ? 0 : config::gamma_h_m(c);
    for (const auto& g : cfg.gd()) {
      gds_.push_back(Gd{g.id(), static_cast<uint16_t>(g.uwb_address()),
                        Eigen::Vector3d(g.x_m(), g.y_m(), config::gd_height_m(cfg, g)), 0});
    }
    const auto url = mav::parse_url(o.mavlink_url.empty() ? default_mavlink_url(cfg.drone(0)) : o.mavlink_url);
    if (url.transport != mav::Transport::kUdpOut) throw std::runtime_error("--mavlink-url must be udpout://HOST:PORT");
    sock_.bind("127.0.0.1", 0);
    sock_.set_peer(url.host, url.port);
    spdlog::info("field-sim: MAVLink to {}, UWB tag at {}, h = {} m, eps_s = {} m, gamma_d = {:.2f} m, "
                 "gamma_h = {:.2f} m, seed {}, speed x{}",
                 url.str(), tag_.link_path(), h_, eps_s_, gamma_d_, gamma_h_, o.seed, o.speed);
    spdlog::info("mission path: {} scans, {:.0f} m, about {:.0f} s of flight at {} m/s ({:.0f} s wall)",
                 path_.scan_xs().size(), path_.length_m(), path_.length_m() / mission_.speed_mps(),
                 mission_.speed_mps(), path_.length_m() / mission_.speed_mps() / o.speed);
  }

  int run() {
    if (!wait_for_ground_station()) return EXIT_FAILURE;
    fly();
    if (shutdown_.requested()) return EXIT_SUCCESS;
    landed();
    spdlog::info("mission complete: {} poses, {} UWB epochs, {} ranges", poses_, epochs_, ranges_);
    for (const auto& g : gds_) spdlog::info("  {}: {} ranges", g.id, g.ranges);
    return EXIT_SUCCESS;
  }

 private:
  uint32_t boot_ms() const {
    return static_cast<uint32_t>(std::chrono::duration_cast<std::chrono::milliseconds>(steady::now() - boot_).count());
  }

  void send(const sim::SimAutopilot::Frame& f) { sock_.send(f.data(), f.size()); }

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

  void send_position(const Eigen::Vector3d& reported, const Eigen::Vector3d& vel) {
    const geo::Geodetic g = home_.to_geodetic(reported);
    const uint32_t ms = boot_ms();
    send(ap_.gps_raw(uint64_t{ms} * 1000, g, GPS_FIX_TYPE_3D_FIX, std::max(gamma_d_, 0.01), std::max(gamma_h_, 0.01)));
    send(ap_.global_position(ms, g, reported.z(), vel));
    ++poses_;
  }

  void heartbeat_if_due(bool armed) {
    if (steady::now() < next_heartbeat_) return;
    send(ap_.heartbeat(armed));
    send(ap_.home_position(home_.home()));
    next_heartbeat_ = steady::now() + std::chrono::seconds(1);
  }

  // On the ground at HOME, disarmed, until the ground station (MAVLink heartbeats) and the UWB
  // gateway (which enters the shell and starts `lec`) are both there.
  bool wait_for_ground_station() {
    const auto deadline = steady::now() + std::chrono::duration<double>(o_.start_timeout_s);
    spdlog::info("waiting for the MAVLink ground station and the UWB reader (lec) ...");
    while (!shutdown_.requested()) {
      heartbeat_if_due(false);
      send_position(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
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

  void fly() {
    const double dt = mission_.waypoint_interval_m() / mission_.speed_mps();  // one pose per Iw
    sim::GaussMarkov ex(sim::sigma_2d_95(gamma_d_), 30.0, rng_), ey(sim::sigma_2d_95(gamma_d_), 30.0, rng_);
    sim::GaussMarkov ez(sim::sigma_1d_95(gamma_h_), 10.0, rng_);
    const sim::TruncatedGaussian uwb(eps_s_ / 2, eps_s_);
    const double los_range = cfg_.error_model().los_range_m();
    const auto start = steady::now();
    double s = 0;
    size_t rr = 0;  // round-robin start: PANS ranges with at most 4 anchors per epoch
    for (uint64_t k = 0; !shutdown_.requested(); ++k) {
      std::this_thread::sleep_until(start + std::chrono::duration_cast<steady::duration>(
                                                std::chrono::duration<double>(k * dt / o_.speed)));
      const Eigen::Vector3d p = path_.at(s);
      const double v = path_.vertical_at(s) ? mission_.climb_rate_mps() : mission_.speed_mps();
      const Eigen::Vector3d next = path_.at(s + v * dt);
      const Eigen::Vector3d vel = (next - p) / dt;
      const Eigen::Vector3d err(ex.step(dt, rng_), ey.step(dt, rng_), ez.step(dt, rng_));
      heartbeat_if_due(true);
      send_position(p + err, vel);

      std::vector<sim::AnchorRange> epoch;
      for (size_t i = 0; i < gds_.size() && epoch.size() < 4; ++i) {
        Gd& g = gds_[(rr + i) % gds_.size()];
        const double slant = (p - g.pos).norm();
        if (slant > los_range) continue;
        epoch.push_back({g.address, std::max(0.0, slant + uwb.draw(rng_))});
        ++g.ranges;
        if (epoch.size() == 4) rr = (rr + i + 1) % gds_.size();
      }
      if (epoch.size() < 4) rr = (rr + 1) % gds_.size();
      if (!epoch.empty()) {
        tag_.emit_epoch(epoch);
        ++epochs_;
        ranges_ += epoch.size();
      }
      service_links(std::chrono::milliseconds(0));
      if (s >= path_.length_m()) break;
      s = std::min(s + v * dt, path_.length_m());
    }
  }

  // Landed at HOME: disarm, as ArduPilot does after landing; keep the link up a moment so the
  // ground station sees it.
  void landed() {
    spdlog::info("landed at HOME, disarming");
    next_heartbeat_ = steady::now();
    const auto until = steady::now() + std::chrono::seconds(2);
    while (steady::now() < until && !shutdown_.requested()) {
      heartbeat_if_due(false);
      send_position(path_.at(path_.length_m()), Eigen::Vector3d::Zero());
      service_links(std::chrono::milliseconds(200));
    }
  }

  Options o_;
  config::StationConfig cfg_;
  ShutdownSignal& shutdown_;
  config::Mission mission_;
  double h_;
  sim::MissionPath path_;
  geo::EnuFrame home_;
  sim::Rng rng_;
  sim::ShellTag tag_;
  net::UdpSocket sock_;
  sim::SimAutopilot ap_;
  std::vector<Gd> gds_;
  double eps_s_ = 0, gamma_d_ = 0, gamma_h_ = 0;
  steady::time_point boot_ = steady::now();
  steady::time_point next_heartbeat_ = steady::now();
  uint64_t poses_ = 0, epochs_ = 0, ranges_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  ShutdownSignal shutdown;
  CLI::App app{
      "uavloc-field-sim: a simulated drone and UWB tag over the real wire protocols.\n"
      "Sends MAVLink v2 (HEARTBEAT, GLOBAL_POSITION_INT, GPS_RAW_INT, HOME_POSITION) over UDP to the MAVLink\n"
      "gateway and DWM1001 `lec` lines over a pseudo-terminal to the UWB gateway, flying the config's mission\n"
      "with the paper's error model. Takes off once both gateways are connected; exits after landing."};
  Options o;
  add_common_options(app, o.common);
  app.add_option("--seed", o.seed, "Random seed of the error model")->capture_default_str();
  app.add_option("--speed", o.speed, "Time acceleration (2 = twice real time)")
      ->check(CLI::Range(0.01, 100.0))
      ->capture_default_str();
  app.add_option("--mavlink-url", o.mavlink_url,
                 "Where the autopilot sends: udpout://HOST:PORT (default: the config's gateway udpin address)");
  app.add_option("--uwb-link", o.uwb_link,
                 "Path of the symlink to the tag's pseudo-terminal (default /tmp/uavloc-uwb-<drone>)");
  app.add_option("--altitude", o.altitude_m, "Flight altitude h above the GDs in metres (default: config)")
      ->check(CLI::PositiveNumber);
  app.add_option("--start-timeout", o.start_timeout_s, "Seconds to wait for both gateways before giving up")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("--no-noise", o.no_noise, "Exact measurements (eps_s = gamma_d = gamma_h = 0)");
  CLI11_PARSE(app, argc, argv);
  setup_logging(o.common.log_level, "field-sim");
  return run_main("field-sim", [&] {
    const auto cfg = config::load(o.common.config_path);
    FieldSim sim(o, cfg, shutdown);
    return sim.run();
  });
}
