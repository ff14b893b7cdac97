#include "uavloc/dashboard/model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace uavloc::dashboard {

void Model::restrict_to(std::set<std::string> gds, std::set<std::string> algorithms) {
  restricted_ = true;
  allowed_gds_ = std::move(gds);
  allowed_algorithms_ = std::move(algorithms);
}

bool Model::admits(const std::string& gd_id, const std::string* algorithm) {
  if (!restricted_) return true;
  bool ok = true;
  if (!allowed_gds_.count(gd_id)) {
    ok = false;
    if (ignored_gds_.size() < kMaxIgnoredIds) ignored_gds_.insert(gd_id);
  }
  if (algorithm && !allowed_algorithms_.empty() && !allowed_algorithms_.count(*algorithm)) {
    ok = false;
    if (ignored_algorithms_.size() < kMaxIgnoredIds) ignored_algorithms_.insert(*algorithm);
  }
  if (!ok) ++ignored_samples_;
  return ok;
}

void Model::set_truth(const std::string& gd_id, double x_m, double y_m, double z_m) {
  if (!admits(gd_id, nullptr)) return;
  GdView& gd = gds_[gd_id];
  gd.gd_id = gd_id;
  gd.truth_known = true;
  gd.truth_x_m = x_m;
  gd.truth_y_m = y_m;
  gd.truth_z_m = z_m;
}

namespace {
bool same_path(const MissionView& a, const MissionView& b) {
  return a.area_x_min_m == b.area_x_min_m && a.area_x_max_m == b.area_x_max_m &&
         a.area_y_min_m == b.area_y_min_m && a.area_y_max_m == b.area_y_max_m &&
         a.scan_spacing_m == b.scan_spacing_m && a.altitude_m == b.altitude_m &&
         a.gd_height_m == b.gd_height_m;
}
constexpr size_t kMaxTrackPoints = 20000;
constexpr double kTrackStep_m = 0.5;
}  // namespace

void Model::set_mission(MissionView m) {
  m.known = true;
  if (!same_path(m, mission_)) progress_.clear();  // a new plan: progress restarts on it
  mission_ = std::move(m);
}

void Model::set_range(const std::string& gd_id, int64_t stamp_ns) {
  if (!admits(gd_id, nullptr)) return;
  GdView& gd = gds_[gd_id];
  gd.gd_id = gd_id;
  gd.last_range_ns = std::max(gd.last_range_ns, stamp_ns);
}

void Model::set_estimate(const std::string& gd_id, const std::string& algorithm, EstimateView e) {
  if (!admits(gd_id, &algorithm)) return;
  GdView& gd = gds_[gd_id];
  gd.gd_id = gd_id;
  gd.estimates[algorithm] = std::move(e);
}

void Model::set_drone(DroneView d) {
  const std::string id = d.drone_id;
  DroneView& slot = drones_[id];
  d.track = std::move(slot.track);
  if (std::isfinite(d.x_m) && std::isfinite(d.y_m)) {
    if (d.track.empty() || std::hypot(d.x_m - d.track.back().x_m, d.y_m - d.track.back().y_m) >=
                               kTrackStep_m) {
      d.track.push_back({d.x_m, d.y_m});
    }
    if (d.track.size() > kMaxTrackPoints) {  // keep every other point: bounded memory
      std::vector<DroneView::PathPoint> thin;
      for (size_t i = 0; i < d.track.size(); i += 2) thin.push_back(d.track[i]);
      thin.push_back(d.track.back());
      d.track = std::move(thin);
    }
  }
  auto it = progress_.find(id);
  if (it == progress_.end()) {
    if (auto path = mission_path(mission_)) it = progress_.emplace(id, PathProgress(*path)).first;
  }
  if (it != progress_.end()) {
    it->second.update(d.x_m, d.y_m, d.z_m, d.stamp_ns);
    d.progress_m = it->second.progress_m();
    d.path_length_m = it->second.length_m();
    d.remaining_s = it->second.remaining_s(mission_.speed_mps);
  }
  slot = std::move(d);
}

void Model::set_service(ServiceView s) {
  const std::string id = s.service;
  services_[id] = std::move(s);
}

void Model::set_service_alive(const std::string& service, bool alive) {
  const auto it = services_.find(service);
  if (it != services_.end()) it->second.alive = alive;
}

Snapshot Model::snapshot(int64_t taken_ns) const {
  Snapshot s;
  s.taken_ns = taken_ns;
  s.mission = mission_;
  s.ignored = Ignored{ignored_gds_.size(), ignored_algorithms_.size(), ignored_samples_};
  s.gds.reserve(gds_.size());
  for (const auto& [id, gd] : gds_) s.gds.push_back(gd);
  for (const auto& [id, d] : drones_) s.drones.push_back(d);
  for (const auto& [id, sv] : services_) s.services.push_back(sv);
  finalize(s);
  return s;
}

size_t truth_gd_count(const Snapshot& s) {
  size_t n = 0;
  for (const auto& gd : s.gds) n += gd.truth_known ? 1 : 0;
  return n;
}

bool is_complete(const Snapshot& s, const std::string& primary) {
  if (!s.mission.known || s.mission.phase != MissionPhase::kDone) return false;
  const size_t truths = truth_gd_count(s);
  if (truths == 0 || truths < s.mission.gd_count) return false;
  std::vector<std::string> algorithms = s.algorithms();
  algorithms.push_back(primary);
  for (const auto& gd : s.gds) {
    if (!gd.truth_known) continue;
    for (const auto& alg : algorithms) {
      const auto it = gd.estimates.find(alg);
      if (it == gd.estimates.end() || !is_settled(it->second.status)) return false;
    }
  }
  return true;
}

bool all_localized(const Snapshot& s, const std::string& primary) {
  size_t truths = 0;
  for (const auto& gd : s.gds) {
    if (!gd.truth_known) continue;
    ++truths;
    const auto it = gd.estimates.find(primary);
    if (it == gd.estimates.end() || it->second.status != EstimateStatus::kFinal) return false;
  }
  return truths > 0;
}

int exit_status(const Snapshot& s, const std::string& primary, bool timed_out) {
  if (timed_out) return kExitTimeout;
  return all_localized(s, primary) ? kExitAllLocalized : kExitNotAllLocalized;
}

std::optional<uint64_t> ranges_counted(const Snapshot& s) {
  std::optional<uint64_t> total;
  for (const auto& sv : s.services) {
    if (sv.kind != "gateway-uwb") continue;
    const auto it = sv.counters.find("published");
    if (it == sv.counters.end()) continue;
    total = total.value_or(0) + it->second;
  }
  return total;
}

std::string progress_line(const Snapshot& s, const std::string& primary) {
  char buf[128];
  std::string out = "phase " + std::string(to_string(s.mission.phase));
  if (s.drones.empty()) out += " | no drone";
  for (const auto& d : s.drones) {
    std::snprintf(buf, sizeof buf, " (%.1f, %.1f, %.1f) ", d.x_m, d.y_m, d.z_m);
    out += " | " + d.drone_id + buf + std::string(to_string(d.link));
  }
  if (const auto r = ranges_counted(s)) out += " | ranges " + std::to_string(*r);
  out += " | " + std::to_string(truth_gd_count(s)) + " GDs:";
  std::vector<std::string> algorithms = s.algorithms();
  if (std::find(algorithms.begin(), algorithms.end(), primary) == algorithms.end()) {
    algorithms.insert(algorithms.begin(), primary);
  }
  for (const auto& alg : algorithms) {
    size_t final_count = 0, provisional = 0;
    for (const auto& gd : s.gds) {
      const auto it = gd.estimates.find(alg);
      if (it == gd.estimates.end()) continue;
      final_count += it->second.status == EstimateStatus::kFinal ? 1 : 0;
      provisional += it->second.status == EstimateStatus::kProvisional ? 1 : 0;
    }
    out += " " + alg + " " + std::to_string(final_count) + " final " + std::to_string(provisional) +
           " prov";
    if (alg != algorithms.back()) out += ",";
  }
  return out;
}

RunPolicy::RunPolicy(Mode mode, int64_t start_ns, double settle_s, double timeout_s,
                     std::string primary)
    : mode_(mode),
      start_ns_(start_ns),
      settle_ns_(static_cast<int64_t>(std::llround(settle_s * 1e9))),
      timeout_ns_(static_cast<int64_t>(std::llround(timeout_s * 1e9))),
      primary_(std::move(primary)) {}

Decision RunPolicy::decide(int64_t now_ns, const Snapshot& s) const {
  const int64_t elapsed = now_ns - start_ns_;
  switch (mode_) {
    case Mode::kLive: return Decision::kContinue;
    case Mode::kOnce: return elapsed >= settle_ns_ ? Decision::kFinished : Decision::kContinue;
    case Mode::kUntilComplete:
      if (is_complete(s, primary_)) return Decision::kFinished;
      return elapsed >= timeout_ns_ ? Decision::kTimedOut : Decision::kContinue;
  }
  return Decision::kContinue;
}

}  // namespace uavloc::dashboard
