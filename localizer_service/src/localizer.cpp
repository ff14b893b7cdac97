#include "uavloc/localization/localizer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "uavloc/localization/robust.hpp"

namespace uavloc::localization {
namespace {

std::map<std::string, double> heights_of(const std::vector<GroundDeviceInfo>& gds) {
  std::map<std::string, double> h;
  for (const auto& g : gds) {
    if (!h.emplace(g.id, g.height_m).second)
      throw std::invalid_argument("duplicate ground device id '" + g.id + "'");
  }
  return h;
}

}  // namespace

std::string_view to_string(Status s) {
  switch (s) {
    case Status::kInsufficient: return "INSUFFICIENT";
    case Status::kProvisional: return "PROVISIONAL";
    case Status::kFinal: return "FINAL";
    case Status::kFailed: return "FAILED";
  }
  return "UNKNOWN";
}

Localizer::Localizer(std::vector<GroundDeviceInfo> gds, LocalizerParams params, const Clock& clock)
    : params_(std::move(params)),
      clock_(clock),
      associator_(params_.association, heights_of(gds), clock) {
  if (gds.empty()) throw std::invalid_argument("no ground devices configured");
  if (params_.algorithms.empty()) throw std::invalid_argument("no algorithm selected");
  for (const auto& name : params_.algorithms) {
    const AlgorithmInfo* a = find_algorithm(name);
    if (!a) throw std::invalid_argument("unknown algorithm '" + name + "'");
    if (std::find(algorithms_.begin(), algorithms_.end(), a) == algorithms_.end())
      algorithms_.push_back(a);  // named twice: run once
  }
  drift_enabled_ = params_.drift.correlation_s > 0 &&
                   std::find(algorithms_.begin(), algorithms_.end(), find_algorithm("robust")) !=
                       algorithms_.end();
  for (auto& g : gds) {
    Gd gd;
    gd.info = g;
    gds_.emplace(g.id, std::move(gd));
  }
}

void Localizer::add(Measurement m) {
  auto it = gds_.find(m.gd_id);
  if (it == gds_.end()) return;  // the associator rejects unknown GDs already
  it->second.measurements.push_back(std::move(m));
  it->second.dirty = true;
  it->second.sorted = false;
  drift_dirty_ = true;
}

void Localizer::add_pose(const std::string& drone_id, const Pose& pose) {
  if (params_.takeoff_at_home && pose.usable) {
    Takeoff& t = takeoffs_[drone_id];
    if (pose.enu_m.z() > params_.takeoff_airborne_z_m &&
        (!t.first_airborne_ns || pose.stamp_ns < *t.first_airborne_ns)) {
      t.first_airborne_ns = pose.stamp_ns;
      t.ground.erase(t.ground.lower_bound(pose.stamp_ns), t.ground.end());
    } else if (pose.enu_m.z() < params_.takeoff_ground_z_m &&
               (!t.first_airborne_ns || pose.stamp_ns < *t.first_airborne_ns)) {
      t.ground[pose.stamp_ns] = pose.enu_m.head<2>();
      constexpr size_t kKeep = 1000;  // the latest ones are the ones that matter
      if (t.ground.size() > kKeep) t.ground.erase(t.ground.begin());
      drift_dirty_ = true;
    }
  }
  for (Measurement& m : associator_.add_pose(drone_id, pose)) add(std::move(m));
}

void Localizer::add_range(const Range& range) {
  RangeOutcome o = associator_.add_range(range);
  if (o.measurement) add(std::move(*o.measurement));
}

void Localizer::set_mission_done(bool done) {
  if (done == mission_done_) return;
  mission_done_ = done;
  finalized_ = false;
  if (done) {
    final_due_ns_ = clock_.now_ns() + s_to_ns(params_.final_grace_s);
  } else {
    // A new flight: back to provisional estimates, recomputed at the next poll.
    for (auto& [id, gd] : gds_) {
      gd.last_computed_ns.reset();
      gd.dirty = true;
    }
  }
}

std::span<const Measurement> Localizer::measurements(std::string_view gd_id) const {
  auto it = gds_.find(gd_id);
  if (it == gds_.end()) return {};
  return it->second.measurements;
}

void Localizer::sort(Gd& gd) const {
  if (gd.sorted) return;
  std::sort(gd.measurements.begin(), gd.measurements.end(), canonical_less);
  gd.sorted = true;
}

std::span<const Measurement> Localizer::prepared(const Gd& gd, std::vector<Measurement>& storage) const {
  std::span<const Measurement> ms = gd.measurements;
  if (!gd.sorted) {  // estimate() on demand between polls
    storage.assign(gd.measurements.begin(), gd.measurements.end());
    std::sort(storage.begin(), storage.end(), canonical_less);
    ms = storage;
  }
  if (params_.apply_time_offset && time_offset_ && time_offset_->offset_s != 0) {
    std::vector<Measurement> shifted;
    shifted.reserve(ms.size());
    for (const Measurement& m : ms) shifted.push_back(retimed(m, time_offset_->offset_s, gd.info.height_m));
    storage = std::move(shifted);
    ms = storage;
  }
  return ms;
}

Result Localizer::run(const AlgorithmInfo& a, const Gd& gd) const {
  if (gd.measurements.empty()) return NotLocalized{"no measurements", 0};
  AlgorithmParams ap = params_.algorithm;
  ap.gd_height_m = gd.info.height_m;
  std::vector<Measurement> storage;
  const std::span<const Measurement> ms = prepared(gd, storage);
  if (a.fn == &robust && drift_) {
    const auto it = drift_->gds.find(gd.info.id);
    if (it != drift_->gds.end()) {
      std::vector<Measurement> corrected;
      corrected.reserve(ms.size());
      for (const Measurement& m : ms) corrected.push_back(drift_->corrected(m, ap.gd_height_m));
      ap.drift_corrected = true;
      ap.drift_sigma_xy_m = drift_->sigma_lin_m;
      ap.drift_cov_m2 = it->second.common_cov_m2;
      ap.drift_crb_m = std::sqrt(it->second.marginal_cov_m2.trace());
      return a.fn(corrected, ap);
    }
  }
  return a.fn(ms, ap);
}

std::vector<DriftFix> Localizer::takeoff_fixes() const {
  std::vector<DriftFix> out;
  for (const auto& [id, t] : takeoffs_) {
    if (!t.first_airborne_ns || t.ground.empty()) continue;
    const auto& [stamp, xy] = *t.ground.rbegin();  // HOME is the ENU origin
    out.push_back({id, stamp, xy, params_.takeoff_sigma_m});
  }
  return out;
}

void Localizer::update_drift() {
  drift_dirty_ = false;
  drift_computed_ns_ = clock_.now_ns();
  if (!drift_enabled_) return;
  std::vector<std::vector<Measurement>> storage(gds_.size());
  std::vector<GdMeasurementsRef> in;
  size_t i = 0;
  for (auto& [id, gd] : gds_) {
    sort(gd);
    AlgorithmParams ap = params_.algorithm;
    ap.gd_height_m = gd.info.height_m;
    in.push_back({id, prepared(gd, storage[i++]), ap});
  }
  drift_ = estimate_drift(in, params_.drift, takeoff_fixes());
}

void Localizer::update_time_offset() {
  if (!params_.estimate_time_offset) return;
  std::vector<GdMeasurements> in;
  for (auto& [id, gd] : gds_) {
    sort(gd);
    AlgorithmParams ap = params_.algorithm;
    ap.gd_height_m = gd.info.height_m;
    in.push_back({gd.measurements, ap});
  }
  auto t = estimate_time_offset(in, params_.time_offset_search_s);
  if (t) time_offset_ = t;
}

Result Localizer::estimate(std::string_view gd_id, std::string_view algorithm) const {
  auto it = gds_.find(gd_id);
  if (it == gds_.end())
    throw std::invalid_argument("unknown ground device '" + std::string(gd_id) + "'");
  const AlgorithmInfo* a = find_algorithm(algorithm);
  if (!a) throw std::invalid_argument("unknown algorithm '" + std::string(algorithm) + "'");
  return run(*a, it->second);
}

void Localizer::compute(Gd& gd, int64_t now_ns, std::vector<EstimateUpdate>& out) const {
  sort(gd);
  for (const AlgorithmInfo* a : algorithms_) {
    EstimateUpdate u;
    u.gd_id = gd.info.id;
    u.algorithm = std::string(a->name);
    u.stamp_ns = now_ns;
    u.z_m = gd.info.height_m;
    u.result = run(*a, gd);
    const bool ok = localized(u.result);
    u.status = finalized_ ? (ok ? Status::kFinal : Status::kFailed)
                          : (ok ? Status::kProvisional : Status::kInsufficient);
    out.push_back(std::move(u));
  }
  gd.dirty = false;
  gd.announced = true;
  gd.last_computed_ns = now_ns;
}

std::vector<EstimateUpdate> Localizer::poll() {
  associator_.expire();
  const int64_t now = clock_.now_ns();
  std::vector<EstimateUpdate> out;
  if (mission_done_ && !finalized_ && now >= final_due_ns_) {
    finalized_ = true;
    update_time_offset();
    update_drift();
    for (auto& [id, gd] : gds_)
      if (gd.info.owned) compute(gd, now, out);
    return out;
  }
  const int64_t period_ns = s_to_ns(params_.provisional_period_s);
  if (drift_enabled_ && drift_dirty_ && (!drift_computed_ns_ || now - *drift_computed_ns_ >= period_ns))
    update_drift();
  for (auto& [id, gd] : gds_) {
    if (!gd.info.owned) continue;
    const bool due = !gd.last_computed_ns || now - *gd.last_computed_ns >= period_ns;
    if (!gd.announced || (gd.dirty && due)) compute(gd, now, out);
  }
  return out;
}

}  // namespace uavloc::localization
