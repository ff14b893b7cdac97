#include "uavloc/sim/flight.hpp"

#include <algorithm>
#include <cmath>

namespace uavloc::sim {

Flight::Flight(const SimSettings& s, const MissionPath& path, std::vector<FlightGd> gds, uint64_t seed,
               unsigned drone_index)
    : s_(s),
      path_(path),
      timeline_(path_, s.speed_mps, s.climb_rate_mps),
      gds_(std::move(gds)),
      dwell_s_(std::max(0.0, s.ground_dwell_s)),
      errors_(s.errors, seed + 1000003ull * drone_index),
      link_(s.link),
      uwb_rng_(make_stream(seed + 1000003ull * drone_index, kStreamUwb)),
      dt_pose_s_(s.waypoint_interval_m / s.speed_mps),
      dt_epoch_s_(1.0 / s.pans.epoch_hz),
      latency_s_(s.pans.uart_latency_ms / 1000.0) {
  stats_.ranges_per_gd.assign(gds_.size(), 0);
  if (gds_.empty()) epochs_done_ = true;
  for (const auto& g : gds_) {
    double offset = 0;
    if (s_.link.anchor_bias_m > 0) {
      Rng r = make_stream(seed, kStreamAnchorBias, g.address);
      offset = std::uniform_real_distribution<double>(-s_.link.anchor_bias_m, s_.link.anchor_bias_m)(r);
    }
    anchor_offset_m_.push_back(offset);
  }
  errors_.schedule_steps(takeoff_s(), touchdown_s());  // STEPS: the jumps happen in the air
}

bool Flight::link_lost(double t_s) const {
  return s_.link_loss_duration_s > 0 && t_s >= s_.link_loss_start_s &&
         t_s < s_.link_loss_start_s + s_.link_loss_duration_s;
}

std::vector<AnchorRange> Flight::epoch(double t_s) {
  const Eigen::Vector3d p = true_position(t_s);
  std::vector<AnchorRange> out;
  size_t i = 0;
  for (; i < gds_.size() && out.size() < s_.pans.max_anchors; ++i) {
    const size_t g = (rr_ + i) % gds_.size();
    const Eigen::Vector3d d = p - gds_[g].pos;
    const double elevation_deg = std::atan2(d.z(), d.head<2>().norm()) * 180.0 / M_PI;
    RangeLoss why = RangeLoss::kNone;
    const auto r = link_.measure(d.norm(), elevation_deg, uwb_rng_, &why, anchor_offset_m_[g]);
    if (!r) {
      stats_.dropouts += why == RangeLoss::kDropout;
      stats_.out_of_range += why == RangeLoss::kOutOfRange;
      continue;
    }
    stats_.nlos += !r->los;
    out.push_back({gds_[g].address, r->slant_m});
    ++stats_.ranges_per_gd[g];
  }
  rr_ = (rr_ + std::max<size_t>(i, 1)) % gds_.size();
  return out;
}

std::optional<FlightEvent> Flight::next() {
  const double end_s = duration_s();
  for (;;) {
    const double t_pose = poses_done_ ? INFINITY : std::min(static_cast<double>(k_pose_) * dt_pose_s_, end_s);
    const double t_epoch = epochs_done_ ? INFINITY : static_cast<double>(k_epoch_) * dt_epoch_s_;
    const double t_line = pending_.empty() ? INFINITY : pending_.front().t_s;
    const double t = std::min({t_pose, t_epoch, t_line});
    if (!std::isfinite(t)) return std::nullopt;
    if (t == t_pose) {
      FlightEvent e;
      e.kind = FlightEvent::Kind::kPose;
      e.t_s = t;
      e.truth = true_position(t);
      e.vel_enu_mps = (true_position(t + 0.1) - e.truth) / 0.1;
      e.error = errors_.step(k_pose_ == 0 ? 0.0 : dt_pose_s_);
      e.mavlink_lost = link_lost(t);
      ++stats_.poses;
      stats_.poses_lost += e.mavlink_lost;
      poses_done_ = t >= end_s;
      ++k_pose_;
      return e;
    }
    if (t == t_epoch) {
      auto ranges = epoch(t);
      ++k_epoch_;
      epochs_done_ = static_cast<double>(k_epoch_) * dt_epoch_s_ > end_s;
      if (ranges.empty()) continue;
      FlightEvent e;
      e.kind = FlightEvent::Kind::kUwbLine;
      e.t_s = t + latency_s_;
      e.ranges = std::move(ranges);
      pending_.push_back(std::move(e));
      continue;
    }
    FlightEvent e = std::move(pending_.front());
    pending_.pop_front();
    ++stats_.epochs;
    stats_.ranges += e.ranges.size();
    return e;
  }
}

}  // namespace uavloc::sim
