#pragma once
// The localizer's core, without DDS: association, per-GD measurement state and the estimate
// status of every configured GD, driven by an injected Clock. The service feeds it samples and
// publishes what poll() returns.
//
// States of one (GD, algorithm) estimate:
//   before the mission is done: INSUFFICIENT (reason) while not localizable, PROVISIONAL once it
//   is; recomputed when the GD has new measurements, at most every provisional_period_s.
//   mission done (set_mission_done(true)) + final_grace_s (for late ranges): every configured GD
//   gets FINAL (localized) or FAILED (reason); a GD with new measurements after that is
//   recomputed (same rate limit) and republished FINAL/FAILED.
//   set_mission_done(false) (a new flight) returns every GD to the provisional states at the
//   next poll().
// Deterministic: a GD's measurements are sorted in canonical order (types.hpp) before every
// computation, so the same measurements in any arrival order give the same estimates.
// Every configured GD is announced by the first poll() (INSUFFICIENT "no measurements" when it
// has none), so a monitor sees every GD from the start.
// Thread-safety: none; use from one thread (the service loop).
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "uavloc/localization/algorithm.hpp"
#include "uavloc/localization/associator.hpp"
#include "uavloc/localization/drift.hpp"
#include "uavloc/localization/time_offset.hpp"
#include "uavloc/runtime/clock.hpp"

namespace uavloc::localization {

enum class Status { kInsufficient, kProvisional, kFinal, kFailed };
std::string_view to_string(Status s);  // "INSUFFICIENT", "PROVISIONAL", "FINAL", "FAILED"

struct GroundDeviceInfo {
  std::string id;
  double height_m = 1;  // antenna z (config::gd_height_m)
  // Estimates are published for owned GDs only (--shard); the others' measurements still feed the
  // drone's drift estimate (drift.hpp), so every shard corrects with the same drift.
  bool owned = true;
};

struct LocalizerParams {
  AssociatorParams association;
  AlgorithmParams algorithm;  // gd_height_m is replaced by each GD's height
  double provisional_period_s = 1;
  double final_grace_s = 1;
  std::vector<std::string> algorithms{"lsq"};
  // The UWB-to-pose time offset (time_offset.hpp): estimated by update_time_offset() (the service
  // calls it periodically; the localizer itself before the final estimates) when estimate is set,
  // and applied to every measurement (waypoint + velocity * offset) when apply is set too.
  bool estimate_time_offset = true;
  bool apply_time_offset = false;
  double time_offset_search_s = 0.5;
  // The drone's GPS drift estimated jointly from every GD (drift.hpp) and corrected in `robust`'s
  // waypoints; off when drift.correlation_s <= 0 (white rolling error) or robust is not selected.
  // Recomputed at most every provisional_period_s while measurements arrive, and for the finals.
  DriftParams drift;
  // The drone takes off from and lands at takeoff_point (ENU; HOME, the origin, by default): its
  // reported positions on the ground (z below takeoff_ground_z_m) within reference_window_s before
  // its first pose above takeoff_airborne_z_m, and within reference_window_s after its last one,
  // are that point plus the GPS error then: two GroundReferences of takeoff_sigma_m placement.
  bool takeoff_at_home = true;
  Eigen::Vector2d takeoff_point_m = Eigen::Vector2d::Zero();
  double takeoff_sigma_m = 0.05;
  double reference_window_s = 30;
  double takeoff_ground_z_m = 0.5;
  double takeoff_airborne_z_m = 2.0;
};

// One estimate to publish.
struct EstimateUpdate {
  std::string gd_id;
  std::string algorithm;
  int64_t stamp_ns = 0;  // Clock time of the computation
  Status status = Status::kInsufficient;
  double z_m = 0;        // the GD's configured height
  Result result;         // Estimate when status is PROVISIONAL/FINAL, NotLocalized otherwise
};

class Localizer {
 public:
  // Throws std::invalid_argument for an unknown algorithm name, no algorithm, no GD or a duplicate
  // GD id. The clock must outlive the localizer.
  Localizer(std::vector<GroundDeviceInfo> gds, LocalizerParams params, const Clock& clock);

  void add_pose(const std::string& drone_id, const Pose& pose);
  void add_range(const Range& range);
  // done_stamp_ns: when the mission ended (MissionState.stamp_ns, the disarm): ground poses stamped
  // later are not references, so the finals do not depend on how many arrived in the grace time
  // (a replay delivers them at another pace).
  void set_mission_done(bool done, std::optional<int64_t> done_stamp_ns = std::nullopt);
  // The mission's rolling accuracy (MissionState.gamma_d_m) for the algorithms' covariances.
  void set_rolling_accuracy(double gamma_d_m) { params_.algorithm.gamma_d_m = gamma_d_m; }

  // Expires pending ranges and returns the estimates due now. Call often (e.g. every 100 ms and
  // after each batch of samples); it does the rate limiting itself.
  std::vector<EstimateUpdate> poll();

  const AssociatorStats& association() const { return associator_.stats(); }
  size_t pending_ranges() const { return associator_.pending(); }
  // Empty for an unknown GD.
  std::span<const Measurement> measurements(std::string_view gd_id) const;
  // Recomputes one GD's estimate now, on demand, without touching the publication state.
  // Throws std::invalid_argument for an unknown GD or algorithm.
  Result estimate(std::string_view gd_id, std::string_view algorithm) const;
  bool mission_done() const { return mission_done_; }
  // Whether the final estimates have been issued (mission done and the grace period over).
  bool finalized() const { return finalized_; }

  // Re-estimates the time offset from every GD's measurements (a few hundred lsq fits: call it
  // every few seconds, not per sample). No-op unless params.estimate_time_offset.
  void update_time_offset();
  const std::optional<TimeOffset>& time_offset() const { return time_offset_; }

  // Re-estimates the drones' drift from every GD's measurements now (poll() does it when due).
  void update_drift(bool for_finals = false);  // for_finals: search the GPS model from the configured one
  const std::optional<DriftTrack>& drift() const { return drift_; }
  // The ground references (takeoff_at_home): per drone seen airborne, its ground phase before
  // takeoff and, once landed, the one after landing.
  std::vector<GroundReference> ground_references() const;
  // Why the joint drift estimate is not available (empty when it is, or when it is off).
  const std::string& drift_unavailable() const { return drift_why_not_; }

 private:
  struct Gd {
    GroundDeviceInfo info;
    std::vector<Measurement> measurements;  // canonical order after sort()
    bool sorted = true;
    bool dirty = false;      // measurements added since the last computation
    bool announced = false;  // at least one update issued
    std::optional<int64_t> last_computed_ns;
  };

  void add(Measurement m);
  Result run(const AlgorithmInfo& a, const Gd& gd) const;
  void compute(Gd& gd, int64_t now_ns, std::vector<EstimateUpdate>& out) const;
  void sort(Gd& gd) const;
  // The GD's measurements as the algorithms get them: canonical order, re-timed by the applied
  // time offset. `storage` holds them when they had to be copied.
  std::span<const Measurement> prepared(const Gd& gd, std::vector<Measurement>& storage) const;

  LocalizerParams params_;
  const Clock& clock_;
  Associator associator_;
  std::vector<const AlgorithmInfo*> algorithms_;
  std::map<std::string, Gd, std::less<>> gds_;
  // Per drone: its usable poses on the ground before its first airborne one and after its last
  // airborne one (stamp -> reported xy), each within reference_window_s of the flight.
  struct GroundPhases {
    std::map<int64_t, Eigen::Vector2d> before, after;
    std::optional<int64_t> first_airborne_ns, last_airborne_ns;
  };
  std::map<std::string, GroundPhases, std::less<>> ground_;
  bool mission_done_ = false;
  int64_t final_due_ns_ = 0;
  int64_t last_flight_input_ns_ = 0;  // Clock time of the last pose or range stamped before DONE
  static constexpr double kMaxFinalWait_s = 30;
  void note_input(int64_t stamp_ns);
  bool finalized_ = false;
  std::optional<TimeOffset> time_offset_;
  bool drift_enabled_ = false;
  bool drift_dirty_ = false;  // measurements added since the last drift estimate
  std::optional<int64_t> drift_computed_ns_;
  std::optional<DriftTrack> drift_;
  std::string drift_why_not_;
  std::optional<int64_t> done_stamp_ns_;
  std::optional<GpsModel> learnt_model_;  // the last search's result, start of the next
  size_t learnt_at_measurements_ = 0;
};

}  // namespace uavloc::localization
