#include "uavloc/dashboard/snapshot.hpp"

#include <algorithm>
#include <set>

namespace uavloc::dashboard {

std::string_view to_string(MissionPhase p) {
  switch (p) {
    case MissionPhase::kPlanned: return "planned";
    case MissionPhase::kFlying: return "flying";
    case MissionPhase::kDone: return "done";
    case MissionPhase::kUnknown: break;
  }
  return "unknown";
}

std::string_view to_string(EstimateStatus s) {
  switch (s) {
    case EstimateStatus::kInsufficient: return "insufficient";
    case EstimateStatus::kProvisional: return "provisional";
    case EstimateStatus::kFinal: return "final";
    case EstimateStatus::kFailed: return "failed";
  }
  return "insufficient";
}

std::string_view to_string(LinkState l) {
  switch (l) {
    case LinkState::kOk: return "ok";
    case LinkState::kLost: return "lost";
    case LinkState::kUnknown: break;
  }
  return "unknown";
}

std::string_view to_string(ServiceState s) {
  switch (s) {
    case ServiceState::kStarting: return "starting";
    case ServiceState::kRunning: return "running";
    case ServiceState::kDegraded: return "degraded";
    case ServiceState::kStopping: return "stopping";
  }
  return "starting";
}

std::vector<std::string> Snapshot::algorithms() const {
  std::set<std::string> names;
  for (const auto& gd : gds) {
    for (const auto& [alg, e] : gd.estimates) names.insert(alg);
  }
  return {names.begin(), names.end()};
}

const GdView* Snapshot::find_gd(std::string_view gd_id) const {
  for (const auto& gd : gds) {
    if (gd.gd_id == gd_id) return &gd;
  }
  return nullptr;
}

int64_t Snapshot::data_now_ns() const {
  int64_t now = 0;
  for (const auto& d : drones) now = std::max(now, d.stamp_ns);
  for (const auto& gd : gds) now = std::max(now, gd.last_range_ns);
  return now;
}

bool has_area(const MissionView& m) {
  return std::isfinite(m.area_x_min_m) && std::isfinite(m.area_x_max_m) &&
         std::isfinite(m.area_y_min_m) && std::isfinite(m.area_y_max_m) &&
         m.area_x_max_m > m.area_x_min_m && m.area_y_max_m > m.area_y_min_m &&
         std::isfinite(m.scan_spacing_m) && m.scan_spacing_m > 0;
}

namespace {

bool is_digit(char c) { return c >= '0' && c <= '9'; }

// -1, 0, 1 by natural order, ignoring the bytewise tie-break.
int natural_compare(std::string_view a, std::string_view b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (is_digit(a[i]) && is_digit(b[j])) {
      // Compare digit runs by value without converting (no overflow): skip leading zeros, then a
      // longer run is larger, equal lengths compare digit by digit.
      size_t ie = i, je = j;
      while (ie < a.size() && is_digit(a[ie])) ++ie;
      while (je < b.size() && is_digit(b[je])) ++je;
      size_t is = i, js = j;
      while (is + 1 < ie && a[is] == '0') ++is;
      while (js + 1 < je && b[js] == '0') ++js;
      const size_t la = ie - is, lb = je - js;
      if (la != lb) return la < lb ? -1 : 1;
      const int c = a.substr(is, la).compare(b.substr(js, lb));
      if (c != 0) return c < 0 ? -1 : 1;
      i = ie;
      j = je;
    } else {
      const auto ca = static_cast<unsigned char>(a[i]), cb = static_cast<unsigned char>(b[j]);
      if (ca != cb) return ca < cb ? -1 : 1;
      ++i;
      ++j;
    }
  }
  const bool a_left = i < a.size(), b_left = j < b.size();
  if (a_left == b_left) return 0;
  return a_left ? 1 : -1;
}

}  // namespace

bool natural_less(std::string_view a, std::string_view b) {
  const int c = natural_compare(a, b);
  if (c != 0) return c < 0;
  return a < b;
}

void finalize(Snapshot& s) {
  std::sort(s.gds.begin(), s.gds.end(),
            [](const GdView& a, const GdView& b) { return natural_less(a.gd_id, b.gd_id); });
  std::sort(s.drones.begin(), s.drones.end(), [](const DroneView& a, const DroneView& b) {
    return natural_less(a.drone_id, b.drone_id);
  });
  std::sort(s.services.begin(), s.services.end(), [](const ServiceView& a, const ServiceView& b) {
    return natural_less(a.service, b.service);
  });
  for (auto& gd : s.gds) {
    for (auto& [alg, e] : gd.estimates) {
      e.error_m = gd.truth_known ? ground_error_m(e.x_m, e.y_m, gd.truth_x_m, gd.truth_y_m) : kNaN;
    }
  }
}

}  // namespace uavloc::dashboard
