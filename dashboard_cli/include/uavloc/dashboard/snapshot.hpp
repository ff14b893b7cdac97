#pragma once
// The dashboard's model types: one Snapshot is everything the views (table, JSON report, and later
// the live full-screen view, CSV, SVG) render. Plain values, no DDS: the executable maps the wire
// types onto these at its edge (STYLE 13), views never see a DDS sample.
//
// A Snapshot built by hand (tests, replays) must go through finalize() before it is rendered:
// finalize() puts GDs, drones and services in their display order and computes every error_m.
// Model::snapshot() (model.hpp) returns finalized snapshots.
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace uavloc::dashboard {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// kUnknown: no MissionState received yet.
enum class MissionPhase { kUnknown, kPlanned, kFlying, kDone };
enum class EstimateStatus { kInsufficient, kProvisional, kFinal, kFailed };
enum class LinkState { kUnknown, kOk, kLost };
enum class ServiceState { kStarting, kRunning, kDegraded, kStopping };

// Lower-case names as they appear in the report and the table: "planned", "final", "ok", ...
// (MissionPhase::kUnknown is "unknown").
std::string_view to_string(MissionPhase p);
std::string_view to_string(EstimateStatus s);
std::string_view to_string(LinkState l);
std::string_view to_string(ServiceState s);

// Provisional or final: the algorithm produced a position.
inline bool is_localized(EstimateStatus s) {
  return s == EstimateStatus::kProvisional || s == EstimateStatus::kFinal;
}
// Final or failed: the algorithm will not change its answer any more.
inline bool is_settled(EstimateStatus s) {
  return s == EstimateStatus::kFinal || s == EstimateStatus::kFailed;
}

struct MissionView {
  bool known = false;  // false until a MissionState arrived; the other fields are then defaults
  std::string mission_id;
  MissionPhase phase = MissionPhase::kUnknown;
  double altitude_m = kNaN;   // h, above the GD antennas
  double gd_height_m = kNaN;  // h0
  double speed_mps = kNaN;
  uint32_t gd_count = 0;
  double eps_s_m = kNaN;
  double gamma_d_m = kNaN;
  double gamma_h_m = kNaN;
  int64_t stamp_ns = 0;  // time of the last phase change
  // The planned path's parameters (MissionState): area in ENU metres about HOME, scan spacing.
  double scan_spacing_m = kNaN;
  double area_x_min_m = kNaN;
  double area_x_max_m = kNaN;
  double area_y_min_m = kNaN;
  double area_y_max_m = kNaN;
};

// Whether the area and scan spacing are known (finite, non-empty area, positive spacing).
bool has_area(const MissionView& m);

struct EstimateView {
  double x_m = kNaN;
  double y_m = kNaN;
  double error_m = kNaN;  // ground-plane distance to the truth, by finalize(); NaN without truth
  double bound_m = kNaN;  // NaN when the algorithm gives none
  double crb_m = kNaN;    // the error model's Cramer-Rao bound (robust); NaN when none
  uint32_t n = 0;         // measurements used
  EstimateStatus status = EstimateStatus::kInsufficient;
  std::string reason;     // why not localized (empty when localized)
  int64_t stamp_ns = 0;
  // Covariance of (x, y) in m^2; NaN when the algorithm gives none.
  double cov_xx_m2 = kNaN;
  double cov_xy_m2 = kNaN;
  double cov_yy_m2 = kNaN;
};

struct GdView {
  std::string gd_id;
  bool truth_known = false;  // false for a GD seen only in estimates; truth_* are then NaN
  double truth_x_m = kNaN;
  double truth_y_m = kNaN;
  double truth_z_m = kNaN;
  std::map<std::string, EstimateView> estimates;  // by algorithm name
  int64_t last_range_ns = 0;  // stamp of the newest RangeSample of this GD (0: none seen)
};

struct DroneView {
  std::string drone_id;
  double x_m = kNaN;
  double y_m = kNaN;
  double z_m = kNaN;
  LinkState link = LinkState::kUnknown;
  int fix_type = 0;  // MAVLink GPS_FIX_TYPE
  int64_t stamp_ns = 0;
  // Mission progress along the planned path (progress.hpp); NaN when the path is unknown.
  double progress_m = kNaN;
  double path_length_m = kNaN;
  double remaining_s = kNaN;  // time left to fly the rest of the path
  // Where the drone has been (ground plane), oldest first, thinned to points >= 0.5 m apart.
  struct PathPoint {
    double x_m;
    double y_m;
  };
  std::vector<PathPoint> track;
};

struct ServiceView {
  std::string service;  // ServiceHealth.service_id
  std::string kind;
  bool alive = false;   // the DDS instance is ALIVE (a writer exists and asserts liveliness)
  ServiceState state = ServiceState::kStarting;
  std::map<std::string, uint64_t> counters;
  std::string last_error;
  int64_t stamp_ns = 0;
  int32_t pid = 0;
};

// Samples the dashboard did not show: GDs and algorithms outside the configured ones (issue 15).
struct Ignored {
  size_t unknown_gds = 0;         // distinct ids (counted up to Model::kMaxIgnoredIds)
  size_t unknown_algorithms = 0;  // distinct names (idem)
  uint64_t samples = 0;           // every ignored sample
  bool any() const { return samples > 0; }
};

struct Snapshot {
  int64_t taken_ns = 0;  // station UTC when the snapshot was taken (0: unknown)
  Ignored ignored;
  MissionView mission;
  std::vector<GdView> gds;            // natural GD order (GD2 before GD10)
  std::vector<DroneView> drones;      // natural drone_id order
  std::vector<ServiceView> services;  // natural service id order

  // Every algorithm that has an estimate for some GD, sorted by name.
  std::vector<std::string> algorithms() const;
  // The GD with this id, or nullptr.
  const GdView* find_gd(std::string_view gd_id) const;
  // The data's own clock: the newest stamp of any drone pose or range (0 when none), so ages
  // read the same against a live mission and a replayed recording.
  int64_t data_now_ns() const;
};

// Natural ("human") order: digit runs compare by numeric value, so "GD2" < "GD10" and
// "drone9" < "drone10"; other characters compare bytewise. A strict total order: strings that are
// naturally equal ("GD2", "GD02") are ordered bytewise, so it can key a std::map.
bool natural_less(std::string_view a, std::string_view b);

struct NaturalLess {
  bool operator()(std::string_view a, std::string_view b) const { return natural_less(a, b); }
};

// Distance in the ground (x, y) plane between an estimate and the truth; NaN if any input is NaN.
inline double ground_error_m(double est_x_m, double est_y_m, double truth_x_m, double truth_y_m) {
  return std::hypot(est_x_m - truth_x_m, est_y_m - truth_y_m);
}

// Sorts gds/drones/services into display order and computes every estimate's error_m (NaN when
// the GD's truth is unknown or the estimate has no position).
void finalize(Snapshot& s);

}  // namespace uavloc::dashboard
