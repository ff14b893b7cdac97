#include "uavloc/localization/localizer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "uavloc/localization/lsq.hpp"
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

void Localizer::note_input(int64_t stamp_ns) {
  // Only what belongs before the mission's end holds the finals back (a landed drone's tag goes on
  // ranging); without a DONE stamp, everything does.
  if (!done_stamp_ns_ || *done_stamp_ns_ <= 0 || stamp_ns <= *done_stamp_ns_) last_flight_input_ns_ = clock_.now_ns();
}

void Localizer::add_pose(const std::string& drone_id, const Pose& pose) {
  note_input(pose.stamp_ns);
  if (params_.takeoff_at_home && pose.usable && pose.enu_m.allFinite()) {
    GroundPhases& g = ground_[drone_id];
    const int64_t t = pose.stamp_ns;
    const int64_t window_ns = s_to_ns(params_.reference_window_s);
    if (pose.enu_m.z() > params_.takeoff_airborne_z_m) {
      if (!g.first_airborne_ns || t < *g.first_airborne_ns) {
        g.first_airborne_ns = t;
        g.before.erase(g.before.lower_bound(t), g.before.end());
      }
      if (!g.last_airborne_ns || t > *g.last_airborne_ns) {
        g.last_airborne_ns = t;
        g.after.erase(g.after.begin(), g.after.upper_bound(t));
      }
    } else if (pose.enu_m.z() < params_.takeoff_ground_z_m) {
      if (!g.first_airborne_ns || t < *g.first_airborne_ns) {
        g.before[t] = pose.enu_m.head<2>();
        // Only the last window before takeoff: the drift then is what the flight's knots meet.
        const int64_t newest = g.before.rbegin()->first;
        g.before.erase(g.before.begin(), g.before.lower_bound(newest - window_ns));
        drift_dirty_ = true;
      } else if (g.last_airborne_ns && t > *g.last_airborne_ns &&
                 (g.after.empty() || t - g.after.begin()->first <= window_ns)) {
        g.after[t] = pose.enu_m.head<2>();  // the first window after landing
        drift_dirty_ = true;
      }
    }
  }
  for (Measurement& m : associator_.add_pose(drone_id, pose)) add(std::move(m));
}

void Localizer::add_range(const Range& range) {
  note_input(range.stamp_ns);
  RangeOutcome o = associator_.add_range(range);
  if (o.measurement) add(std::move(*o.measurement));
}

void Localizer::set_mission_done(bool done, std::optional<int64_t> done_stamp_ns) {
  if (done) done_stamp_ns_ = done_stamp_ns;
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

namespace {
// robust's estimate of the GD module's range offset, after what the estimate rests on.
std::string with_range_bias(const std::string& note, const Estimate& e) {
  if (!std::isfinite(e.range_bias_m)) return note;
  char buf[48];
  std::snprintf(buf, sizeof buf, "range bias %+.3f m", e.range_bias_m);
  return note.empty() ? std::string(buf) : std::string(buf) + "; " + note;
}
}  // namespace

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
      Result r = a.fn(corrected, ap);
      if (auto* e = std::get_if<Estimate>(&r)) e->note = with_range_bias(drift_->note, *e);
      return r;
    }
  }
  if (a.fn == &lsq && drift_) {
    // lsq's region sees the GPS error the joint fit estimated over this GD's measurements.
    Eigen::Matrix2d m2 = Eigen::Matrix2d::Zero();
    size_t n = 0;
    for (const Measurement& m : ms) {
      const auto d = drift_->drones.find(m.drone_id);
      if (d == drift_->drones.end()) continue;
      const Eigen::Vector2d e = d->second.at(m.stamp_ns);
      m2 += e * e.transpose();
      ++n;
    }
    if (n > 0) {
      ap.gps_error_m2 = m2 / static_cast<double>(n);
      if (const auto g = drift_->gds.find(gd.info.id); g != drift_->gds.end()) ap.gps_error_m2 += g->second.common_cov_m2;
    }
  }
  Result r = a.fn(ms, ap);
  if (auto* e = std::get_if<Estimate>(&r); e && a.fn == &robust && drift_enabled_) {
    e->note = drift_ ? "per-GD fit: not localizable in the joint drift fit"
                     : "per-GD fit, no GPS drift correction: " +
                           (drift_why_not_.empty() ? std::string("not estimated yet") : drift_why_not_);
    e->note = with_range_bias(e->note, *e);
  }
  return r;
}

std::vector<GroundReference> Localizer::ground_references() const {
  std::vector<GroundReference> out;
  auto add = [&](const std::string& id, const char* phase, const std::map<int64_t, Eigen::Vector2d>& samples) {
    if (samples.empty()) return;
    GroundReference r;
    r.drone_id = id;
    r.phase = phase;
    r.survey_sigma_m = params_.takeoff_sigma_m;
    for (const auto& [t, xy] : samples) r.samples.emplace_back(t, xy - params_.takeoff_point_m);
    out.push_back(std::move(r));
  };
  for (const auto& [id, g] : ground_) {
    if (!g.first_airborne_ns) continue;
    add(id, "before takeoff", g.before);
    std::map<int64_t, Eigen::Vector2d> after = g.after;
    if (done_stamp_ns_) after.erase(after.upper_bound(*done_stamp_ns_), after.end());
    add(id, "after landing", after);
  }
  return out;
}

void Localizer::update_drift(bool for_finals) {
  drift_dirty_ = false;
  drift_computed_ns_ = clock_.now_ns();
  if (!drift_enabled_) return;
  std::vector<std::vector<Measurement>> storage(gds_.size());
  std::vector<GdMeasurementsRef> in;
  size_t i = 0, total = 0;
  for (auto& [id, gd] : gds_) {
    sort(gd);
    AlgorithmParams ap = params_.algorithm;
    ap.gd_height_m = gd.info.height_m;
    in.push_back({id, prepared(gd, storage[i++]), ap});
    total += gd.measurements.size();
  }
  // The GPS model is searched for the finals and, while flying, whenever the data doubled since the
  // last search; in between the last model is refitted (a search costs tens of fits). After the
  // finals, late data (the landed drone's last poses, a range stamped after DONE) refits the
  // finals' model: a full search then would only delay a shutdown that may already be waiting.
  DriftParams dp = params_.drift;
  constexpr size_t kFirstSearch = 500;  // measurements: below, the configured model
  const bool search = for_finals || (!finalized_ && total >= kFirstSearch &&
                                     (!learnt_model_ || total >= 2 * learnt_at_measurements_));
  if (!search) dp.learn = false;
  drift_why_not_.clear();
  const std::vector<GroundReference> refs = ground_references();
  // The finals search from the configured model, not from the last provisional one: they then
  // depend on the data alone, not on when the provisional searches happened (a replay, a restart).
  const GpsModel* start = !for_finals && learnt_model_ ? &*learnt_model_ : nullptr;
  drift_ = estimate_drift(in, dp, refs, &drift_why_not_, start);
  if (drift_ && search && dp.learn) {
    learnt_model_ = drift_->model;
    learnt_at_measurements_ = total;
  }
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
  // Finals once the mission is done, final_grace_s has passed, and nothing stamped before its end
  // arrived for final_grace_s: a localizer that joins late is still receiving the flight's
  // history when DONE comes (the topics arrive independently), and finals made from part of it
  // would be final. At most kMaxFinalWait_s later whatever still trickles in.
  const bool quiet = now - last_flight_input_ns_ >= s_to_ns(params_.final_grace_s) ||
                     now >= final_due_ns_ + s_to_ns(kMaxFinalWait_s);
  if (mission_done_ && !finalized_ && now >= final_due_ns_ && quiet) {
    finalized_ = true;
    update_time_offset();
    update_drift(/*for_finals=*/true);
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
