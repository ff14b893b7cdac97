#include "uavloc/sim/sim_config.hpp"

#include <cmath>
#include <stdexcept>

namespace uavloc::sim {

SimSettings settings_from_config(const config::StationConfig& cfg_in, double altitude_m) {
  auto cfg = cfg_in;
  if (altitude_m > 0) cfg.mutable_mission()->set_altitude_m(altitude_m);  // gammas follow the flown h
  const auto& m = cfg.mission();
  const auto& sim = cfg.simulation();
  SimSettings s;
  s.h_m = m.altitude_m();
  s.path = PathParams{m.area().x_min_m(), m.area().x_max_m(), m.area().y_min_m(), m.area().y_max_m(),
                      m.scan_spacing_m(), s.h_m, m.gd_height_m(),
                      Eigen::Vector2d(sim.launch_east_m(), sim.launch_north_m())};
  s.speed_mps = m.speed_mps();
  s.climb_rate_mps = m.climb_rate_mps();
  s.waypoint_interval_m = m.waypoint_interval_m();
  switch (sim.noise()) {
    case config::Simulation::WHITE: s.errors.mode = NoiseMode::kWhite; break;
    case config::Simulation::NONE: s.errors.mode = NoiseMode::kNone; break;
    case config::Simulation::RANDOM_WALK: s.errors.mode = NoiseMode::kRandomWalk; break;
    case config::Simulation::STEPS: s.errors.mode = NoiseMode::kSteps; break;
    case config::Simulation::MIXTURE: s.errors.mode = NoiseMode::kMixture; break;
    default: s.errors.mode = NoiseMode::kPaper; break;
  }
  s.errors.eps_s_m = cfg.error_model().eps_s_m();
  s.errors.gamma_d_m = config::gamma_d_m(cfg);
  s.errors.gamma_h_m = config::gamma_h_m(cfg);
  s.errors.uwb = sim.uwb_error();
  s.errors.gps = sim.gps_error();
  s.errors.baro = sim.baro_error();
  s.errors.gps_tau_s = sim.gps_tau_s();
  s.errors.baro_tau_s = sim.baro_tau_s();
  if (sim.has_gps_walk_m_per_sqrt_s()) s.errors.gps_walk_m_per_sqrt_s = sim.gps_walk_m_per_sqrt_s();
  if (sim.has_gps_bias_m()) s.errors.gps_bias_m = sim.gps_bias_m();
  s.errors.gps_steps = sim.gps_steps();
  s.errors.gps_step_m = sim.gps_step_m();
  s.errors.gps_white_fraction = sim.gps_white_fraction();
  const auto& em = cfg.error_model();
  s.link.environment = static_cast<Environment>(
      static_cast<int>(sim.has_environment() ? sim.environment() : em.environment()));
  s.link.los_range_m = cfg.error_model().los_range_m();
  s.link.nlos_range_m = cfg.error_model().nlos_range_m();
  s.link.nlos_bias_m = sim.has_nlos_bias_m() ? sim.nlos_bias_m() : em.nlos_bias_m();
  s.link.dropout_probability = sim.dropout_probability();
  s.link.anchor_bias_m = sim.anchor_bias_m();
  s.link.range_scale = sim.range_scale();
  s.pans.max_anchors = sim.pans_max_anchors();
  s.pans.epoch_hz = sim.pans_epoch_hz();
  s.pans.uart_latency_ms = sim.uart_latency_ms();
  s.link_loss_start_s = sim.link_loss_start_s();
  s.link_loss_duration_s = sim.link_loss_duration_s();
  s.drones = sim.drones();
  s.ground_dwell_s = sim.ground_dwell_s();
  s.autopilot_home_at_launch = sim.autopilot_home_at_launch();
  if (!(s.speed_mps > 0) || !(s.climb_rate_mps > 0) || !(s.waypoint_interval_m > 0)) {
    throw std::invalid_argument("config mission: speed_mps, climb_rate_mps and waypoint_interval_m must be > 0");
  }
  if (s.pans.max_anchors < 1 || !(s.pans.epoch_hz > 0)) {
    throw std::invalid_argument("config simulation: pans_max_anchors >= 1 and pans_epoch_hz > 0 required");
  }
  if (s.link.dropout_probability < 0 || s.link.dropout_probability > 1) {
    throw std::invalid_argument("config simulation: dropout_probability must be in [0, 1]");
  }
  if (s.drones < 1) throw std::invalid_argument("config simulation: drones must be >= 1");
  validate(s);
  sync_link(s);
  return s;
}

void validate(const SimSettings& s) {
  const auto& e = s.errors;
  if ((e.gps_walk_m_per_sqrt_s && !(*e.gps_walk_m_per_sqrt_s >= 0)) || (e.gps_bias_m && !(*e.gps_bias_m >= 0))) {
    throw std::invalid_argument("config simulation: gps_walk_m_per_sqrt_s and gps_bias_m must be >= 0");
  }
  if (!(e.gps_step_m >= 0)) throw std::invalid_argument("config simulation: gps_step_m must be >= 0");
  if (!(e.gps_white_fraction >= 0 && e.gps_white_fraction <= 1)) {
    throw std::invalid_argument("config simulation: gps_white_fraction must be in [0, 1]");
  }
  if (!(s.link.anchor_bias_m >= 0)) throw std::invalid_argument("config simulation: anchor_bias_m must be >= 0");
  if (!(s.link.range_scale > -1)) throw std::invalid_argument("config simulation: range_scale must be > -1");
  if (!(s.ground_dwell_s >= 0)) throw std::invalid_argument("config simulation: ground_dwell_s must be >= 0");
  if (!std::isfinite(s.path.home_xy.x()) || !std::isfinite(s.path.home_xy.y())) {
    throw std::invalid_argument("config simulation: launch_east_m / launch_north_m must be finite");
  }
}

NoiseMode parse_noise_mode(const std::string& s) {
  if (s == "paper") return NoiseMode::kPaper;
  if (s == "white") return NoiseMode::kWhite;
  if (s == "none") return NoiseMode::kNone;
  if (s == "random-walk" || s == "random_walk") return NoiseMode::kRandomWalk;
  if (s == "steps") return NoiseMode::kSteps;
  if (s == "mixture") return NoiseMode::kMixture;
  throw std::invalid_argument("--noise: '" + s + "' is not one of paper, white, none, random-walk, steps, mixture");
}

Environment parse_environment(const std::string& s) {
  if (s == "open") return Environment::kOpen;
  if (s == "sub-urban" || s == "suburban") return Environment::kSuburban;
  if (s == "urban") return Environment::kUrban;
  if (s == "dense") return Environment::kDense;
  if (s == "high-rise" || s == "highrise") return Environment::kHighrise;
  throw std::invalid_argument("--environment: '" + s + "' is not one of open, sub-urban, urban, dense, high-rise");
}

const char* to_string(NoiseMode m) {
  switch (m) {
    case NoiseMode::kPaper: return "paper";
    case NoiseMode::kWhite: return "white";
    case NoiseMode::kNone: return "none";
    case NoiseMode::kRandomWalk: return "random-walk";
    case NoiseMode::kSteps: return "steps";
    case NoiseMode::kMixture: return "mixture";
  }
  return "?";
}

const char* to_string(Environment e) {
  switch (e) {
    case Environment::kOpen: return "open";
    case Environment::kSuburban: return "sub-urban";
    case Environment::kUrban: return "urban";
    case Environment::kDense: return "dense";
    case Environment::kHighrise: return "high-rise";
  }
  return "?";
}

}  // namespace uavloc::sim
