#include "uavloc/localization/associator.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace uavloc::localization {

double ground_distance_m(double slant_m, double waypoint_z_m, double gd_z_m) {
  const double dz = waypoint_z_m - gd_z_m;
  return std::sqrt(std::max(0.0, slant_m * slant_m - dz * dz));
}

bool canonical_less(const Measurement& a, const Measurement& b) {
  if (a.stamp_ns != b.stamp_ns) return a.stamp_ns < b.stamp_ns;
  if (a.drone_id != b.drone_id) return a.drone_id < b.drone_id;
  if (a.slant_m != b.slant_m) return a.slant_m < b.slant_m;
  for (int i = 0; i < 3; ++i)
    if (a.waypoint_m(i) != b.waypoint_m(i)) return a.waypoint_m(i) < b.waypoint_m(i);
  return false;
}

std::string_view to_string(RejectReason r) {
  switch (r) {
    case RejectReason::kBadSlant: return "bad_slant";
    case RejectReason::kUnknownGd: return "unknown_gd";
    case RejectReason::kTooOld: return "too_old";
    case RejectReason::kPoseGap: return "pose_gap";
    case RejectReason::kUnusablePose: return "unusable_pose";
    case RejectReason::kNoPose: return "no_pose";
    case RejectReason::kImplausibleSlant: return "implausible_slant";
    case RejectReason::kFromFuture: return "from_future";
  }
  return "unknown";
}

std::string_view to_string(PoseReject r) {
  switch (r) {
    case PoseReject::kFromFuture: return "from_future";
    case PoseReject::kOutOfArea: return "out_of_area";
    case PoseReject::kJump: return "jump";
  }
  return "unknown";
}

uint64_t AssociatorStats::rejected_total() const {
  return std::accumulate(rejected.begin(), rejected.end(), uint64_t{0});
}

Associator::Associator(AssociatorParams params, std::map<std::string, double> gd_heights_m,
                       const Clock& clock)
    : params_(params), gd_heights_m_(std::move(gd_heights_m)), clock_(clock) {}

size_t Associator::pending() const {
  size_t n = 0;
  for (const auto& [id, d] : drones_) n += d.pending.size();
  return n;
}

void Associator::insert_pose(Drone& d, const Pose& pose) {
  auto& ps = d.poses;
  if (ps.empty() || pose.stamp_ns > ps.back().stamp_ns) {
    ps.push_back(pose);
  } else {
    // Out of order (or a repeated stamp): keep the buffer sorted, the latest copy of a stamp wins.
    auto it = std::lower_bound(ps.begin(), ps.end(), pose.stamp_ns,
                               [](const Pose& p, int64_t t) { return p.stamp_ns < t; });
    if (it != ps.end() && it->stamp_ns == pose.stamp_ns) {
      *it = pose;
    } else {
      ps.insert(it, pose);
    }
  }
}

std::optional<PoseReject> Associator::check_pose(Drone& d, const Pose& pose) {
  if (static_cast<double>(pose.stamp_ns - clock_.now_ns()) > params_.max_future_s * 1e9)
    return PoseReject::kFromFuture;
  if (!pose.usable) return std::nullopt;  // never used for association: its position does not matter
  const auto& e = pose.enu_m;
  if (params_.area_x_min_m <= params_.area_x_max_m &&
      !(e.x() >= params_.area_x_min_m && e.x() <= params_.area_x_max_m && e.y() >= params_.area_y_min_m &&
        e.y() <= params_.area_y_max_m))
    return PoseReject::kOutOfArea;
  if (!std::isfinite(params_.max_speed_mps)) return std::nullopt;
  // The latest usable pose before this one.
  const Pose* prev = nullptr;
  for (auto it = d.poses.rbegin(); it != d.poses.rend(); ++it)
    if (it->stamp_ns < pose.stamp_ns && it->usable) {
      prev = &*it;
      break;
    }
  auto too_fast = [&](const Pose& a, const Pose& b) {
    const double dt = std::abs(ns_to_s(b.stamp_ns - a.stamp_ns));
    return (b.enu_m - a.enu_m).norm() > params_.max_speed_mps * dt + params_.pose_noise_m;
  };
  if (!prev || !too_fast(*prev, pose)) {
    d.jumps.clear();
    return std::nullopt;
  }
  // A jump. Three in a row that agree with each other are where the drone really is.
  if (!d.jumps.empty() && too_fast(d.jumps.back(), pose)) d.jumps.clear();
  d.jumps.push_back(pose);
  if (d.jumps.size() < 3) return PoseReject::kJump;
  d.jumps.front().usable = false;  // no range is interpolated across the jump itself
  for (const Pose& j : d.jumps) insert_pose(d, j);
  d.jumps.clear();
  return PoseReject::kJump;  // already inserted, with the two before it
}

std::vector<Measurement> Associator::add_pose(const std::string& drone_id, const Pose& pose) {
  ++stats_.poses;
  Drone& d = drones_[drone_id];
  if (const auto why = check_pose(d, pose)) {
    ++stats_.poses_rejected[static_cast<size_t>(*why)];
    if (d.poses.empty()) return {};
  } else {
    insert_pose(d, pose);
  }
  auto& ps = d.poses;
  prune(d);

  std::vector<Measurement> out;
  const int64_t newest = ps.back().stamp_ns;
  for (auto it = d.pending.begin(); it != d.pending.end() && it->first <= newest;) {
    RangeOutcome o = resolve(d, it->second.range, it->second.t_ns);
    if (o.measurement) out.push_back(std::move(*o.measurement));
    it = d.pending.erase(it);
  }
  return out;
}

RangeOutcome Associator::add_range(const Range& range) {
  ++stats_.ranges;
  RangeOutcome o;
  if (!std::isfinite(range.slant_m) || range.slant_m <= 0) {
    reject(*(o.rejected = RejectReason::kBadSlant));
    return o;
  }
  if (range.slant_m > params_.max_slant_m) {
    reject(*(o.rejected = RejectReason::kImplausibleSlant));
    return o;
  }
  if (!gd_heights_m_.count(range.gd_id)) {
    reject(*(o.rejected = RejectReason::kUnknownGd));
    return o;
  }
  if (static_cast<double>(range.stamp_ns - clock_.now_ns()) > params_.max_future_s * 1e9) {
    reject(*(o.rejected = RejectReason::kFromFuture));
    return o;
  }
  const int64_t t_ns = range.stamp_ns - s_to_ns(params_.latency_s);
  Drone& d = drones_[range.drone_id];
  if (!d.poses.empty() && d.poses.back().stamp_ns >= t_ns) return resolve(d, range, t_ns);

  d.pending.emplace(t_ns, Pending{range, t_ns, clock_.now_ns()});
  if (d.pending.size() > params_.max_pending) {
    // The drone's poses are not coming; drop the oldest wait rather than grow without bound.
    const bool evicted_self = d.pending.begin()->second.t_ns == t_ns && d.pending.count(t_ns) == 1;
    d.pending.erase(d.pending.begin());
    reject(RejectReason::kNoPose);
    if (evicted_self) o.rejected = RejectReason::kNoPose;
  }
  return o;
}

RangeOutcome Associator::resolve(const Drone& d, const Range& r, int64_t t_ns) {
  RangeOutcome o;
  const auto& ps = d.poses;
  if (t_ns < ps.front().stamp_ns) {
    reject(*(o.rejected = RejectReason::kTooOld));
    return o;
  }
  // First pose at or after t; exists because the caller checked ps.back().stamp_ns >= t.
  auto hi = std::lower_bound(ps.begin(), ps.end(), t_ns,
                             [](const Pose& p, int64_t t) { return p.stamp_ns < t; });
  const Pose& p1 = *hi;
  const Pose& p0 = p1.stamp_ns == t_ns ? p1 : *std::prev(hi);
  if (ns_to_s(p1.stamp_ns - p0.stamp_ns) > params_.max_pose_gap_s) {
    reject(*(o.rejected = RejectReason::kPoseGap));
    return o;
  }
  if (!p0.usable || !p1.usable) {
    reject(*(o.rejected = RejectReason::kUnusablePose));
    return o;
  }
  Eigen::Vector3d w = p1.enu_m;
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  if (p1.stamp_ns != p0.stamp_ns) {
    const double a = static_cast<double>(t_ns - p0.stamp_ns) /
                     static_cast<double>(p1.stamp_ns - p0.stamp_ns);
    w = p0.enu_m + a * (p1.enu_m - p0.enu_m);
    v = (p1.enu_m - p0.enu_m) / ns_to_s(p1.stamp_ns - p0.stamp_ns);
  } else if (hi != ps.begin() && std::prev(hi)->usable &&
             ns_to_s(p1.stamp_ns - std::prev(hi)->stamp_ns) <= params_.max_pose_gap_s) {
    const Pose& q = *std::prev(hi);  // exactly at a pose: the velocity of the segment before it
    v = (p1.enu_m - q.enu_m) / ns_to_s(p1.stamp_ns - q.stamp_ns);
  }
  Measurement m;
  m.gd_id = r.gd_id;
  m.drone_id = r.drone_id;
  m.stamp_ns = r.stamp_ns;
  m.waypoint_m = w;
  m.velocity_mps = v;
  m.slant_m = r.slant_m;
  m.ground_m = ground_distance_m(r.slant_m, w.z(), gd_heights_m_.at(r.gd_id));
  ++stats_.measurements;
  o.measurement = std::move(m);
  return o;
}

void Associator::prune(Drone& d) const {
  auto& ps = d.poses;
  const int64_t cutoff = ps.back().stamp_ns - s_to_ns(params_.pose_buffer_s);
  // Keep the last pose at or before the cutoff: it brackets ranges at the window's start.
  while (ps.size() >= 2 && ps[1].stamp_ns <= cutoff) ps.pop_front();
}

size_t Associator::expire() {
  const int64_t now = clock_.now_ns();
  const int64_t timeout_ns = s_to_ns(params_.pending_timeout_s);
  size_t n = 0;
  for (auto& [id, d] : drones_) {
    for (auto it = d.pending.begin(); it != d.pending.end();) {
      if (now - it->second.arrival_ns > timeout_ns) {
        reject(RejectReason::kNoPose);
        it = d.pending.erase(it);
        ++n;
      } else {
        ++it;
      }
    }
  }
  return n;
}

}  // namespace uavloc::localization
