#include "uavloc/localizer_config/params.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace uavloc::localization {

LocalizerParams params_from_config(const config::StationConfig& cfg, const ParamOverrides& opt) {
  const auto& l = cfg.localizer();
  LocalizerParams p;
  p.association.latency_s = opt.range_latency_ms.value_or(l.range_latency_ms()) * 1e-3;
  if (p.association.latency_s < 0)
    throw std::invalid_argument("localizer.range_latency_ms must not be negative");
  p.association.max_pose_gap_s = l.max_pose_gap_s();
  p.association.pose_buffer_s = l.pose_buffer_s();
  p.association.pending_timeout_s = opt.pending_timeout_s;
  // Plausibility (issue 15), from the config's physics: the radio's range, the drones' top speed
  // (in station time: the simulator at --speed X flies X times faster) with room for the GPS noise
  // between two poses (5 sigma of their difference; gamma_d is a 95 % horizontal radius, 2.45
  // sigma), the mission area grown by the radio's range (from farther away nothing is heard).
  // A stamp 10 s ahead of the station clock is a broken clock, not network delay.
  double max_range = 0, max_speed = 0;
  for (const auto& d : cfg.drone()) {
    max_range = std::max(max_range, d.uwb_max_range_m());
    max_speed = std::max(max_speed, d.max_speed_mps());
  }
  if (!(max_speed > 0)) throw std::invalid_argument("drone.max_speed_mps must be > 0");
  p.association.max_slant_m = max_range > 0 ? max_range : std::numeric_limits<double>::infinity();
  p.association.max_future_s = 10;
  p.association.max_speed_mps = max_speed * std::max(opt.time_scale, 1e-9);
  p.association.pose_noise_m = 5 * std::sqrt(2.0) * config::gamma_d_m(cfg) / 2.45;
  const auto& area = cfg.mission().area();
  p.association.area_x_min_m = area.x_min_m() - max_range;
  p.association.area_x_max_m = area.x_max_m() + max_range;
  p.association.area_y_min_m = area.y_min_m() - max_range;
  p.association.area_y_max_m = area.y_max_m() + max_range;
  p.algorithm.min_ground_distance_m = l.min_ground_distance_m();
  p.algorithm.eps_s_m = cfg.error_model().eps_s_m();
  p.algorithm.gamma_d_m = config::gamma_d_m(cfg);  // until MissionState says otherwise
  p.algorithm.gamma_h_m = config::gamma_h_m(cfg);
  const auto& em = cfg.error_model();
  p.algorithm.environment = static_cast<Environment>(static_cast<int>(em.environment()));
  p.algorithm.nlos_bias_m = em.nlos_bias_m();
  p.algorithm.nlos_range_m = em.nlos_range_m();
  p.algorithm.range_bias_sigma_m = em.range_bias_sigma_m();
  if (!(p.algorithm.range_bias_sigma_m >= 0) || !(p.algorithm.range_bias_sigma_m < 10))
    throw std::invalid_argument("error_model.range_bias_sigma_m must be in [0, 10) m");
  p.algorithm.range_scale_sigma = em.range_scale_sigma();
  if (!(p.algorithm.range_scale_sigma >= 0) || !(p.algorithm.range_scale_sigma < 0.5))
    throw std::invalid_argument("error_model.range_scale_sigma must be in [0, 0.5)");
  if (!(p.algorithm.nlos_bias_m >= 0))
    throw std::invalid_argument("error_model.nlos_bias_m must be >= 0");
  p.algorithm.target_ground_m = l.target_ground_distance_m();
  p.algorithm.ground_tolerance_m = l.ground_tolerance_m();
  p.algorithm.min_angle_deg = l.min_angle_deg();
  if (l.robust_loss() != "huber" && l.robust_loss() != "cauchy")
    throw std::invalid_argument("localizer.robust_loss '" + l.robust_loss() +
                                "': expected \"huber\" or \"cauchy\"");
  p.algorithm.robust_huber = l.robust_loss() == "huber";
  p.algorithm.robust_loss_scale = l.robust_loss_scale();
  p.algorithm.robust_min_d_over_h = l.robust_min_d_over_h();
  if (!(p.algorithm.target_ground_m > 0) || !(p.algorithm.ground_tolerance_m > 0) ||
      !(p.algorithm.robust_loss_scale > 0) || p.algorithm.min_angle_deg < 0 ||
      p.algorithm.min_angle_deg > 60)
    throw std::invalid_argument("localizer: target_ground_distance_m, ground_tolerance_m and "
                                "robust_loss_scale must be > 0, min_angle_deg in [0, 60]");
  p.provisional_period_s = l.provisional_period_s();
  p.final_grace_s = l.final_grace_s();
  p.algorithms = opt.algorithms;
  if (p.algorithms.empty()) p.algorithms.assign(l.algorithms().begin(), l.algorithms().end());
  if (p.algorithms.empty())
    for (const auto& a : algorithms()) p.algorithms.emplace_back(a.name);
  for (const auto& a : p.algorithms)
    if (!find_algorithm(a))
      throw std::invalid_argument("unknown algorithm '" + a + "' (localizer.algorithms)");
  p.estimate_time_offset = true;
  p.apply_time_offset = opt.apply_time_offset || l.apply_time_offset();
  p.time_offset_search_s = l.time_offset_search_s();
  if (!(opt.time_scale > 0)) throw std::invalid_argument("--time-scale must be > 0");
  p.drift.correlation_s = l.drift_correlation_s() / opt.time_scale;
  p.drift.knot_spacing_s = l.drift_knot_spacing_s() / opt.time_scale;
  // With HOME taken from the autopilot the ENU origin is where the drone's own GPS put it: standing
  // there says nothing about the drift.
  bool home_from_autopilot = false;
  for (const auto& d : cfg.drone()) home_from_autopilot = home_from_autopilot || d.home_from_autopilot();
  p.takeoff_at_home = l.takeoff_at_home() && !home_from_autopilot;
  p.takeoff_sigma_m = l.takeoff_position_sigma_m();
  p.reference_window_s = l.reference_window_s() / opt.time_scale;
  if (!(p.reference_window_s > 0))
    throw std::invalid_argument("localizer.reference_window_s must be > 0");
  p.drift.learn = l.learn_gps_model();
  if (cfg.has_takeoff_point()) {
    p.takeoff_point_m = Eigen::Vector2d(cfg.takeoff_point().x_m(), cfg.takeoff_point().y_m());
    if (!p.takeoff_point_m.allFinite())
      throw std::invalid_argument("takeoff_point: x_m and y_m must be finite");
  }
  if (!(p.takeoff_sigma_m > 0))
    throw std::invalid_argument("localizer.takeoff_position_sigma_m must be > 0");
  if (p.drift.correlation_s < 0 || !(p.drift.knot_spacing_s > 0))
    throw std::invalid_argument("localizer: drift_correlation_s must be >= 0 (0: off) and "
                                "drift_knot_spacing_s > 0");
  return p;
}

}  // namespace uavloc::localization
