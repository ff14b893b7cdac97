#pragma once
// The dashboard's model (eCAL mon_cli style model/view split): the latest value of every topic,
// fed by the executable's DDS handlers through plain-value setters, read by the views as Snapshots.
// Also the rules the executable runs by: when a mission is complete, the exit status, the progress
// line and the stop decision of each mode, all pure functions of a Snapshot and a time.
//
// Thread-safety: Model is not synchronised. The executable feeds and reads it from the service
// loop thread only (every handler and periodic task runs there); a view on another thread would
// take snapshot() under a lock of its own.
#include <cstdint>
#include <map>
#include <set>
#include <optional>
#include <string>

#include "uavloc/dashboard/progress.hpp"
#include "uavloc/dashboard/snapshot.hpp"

namespace uavloc::dashboard {

class Model {
 public:
  // Only these GDs (and, when not empty, these algorithms) are shown and count toward completion;
  // samples of others are counted (Snapshot::ignored), never rows: memory stays bounded whatever
  // arrives. Without a call every GD and algorithm is shown.
  void restrict_to(std::set<std::string> gds, std::set<std::string> algorithms);
  static constexpr size_t kMaxIgnoredIds = 1000;

  void set_truth(const std::string& gd_id, double x_m, double y_m, double z_m);
  // Keeps the latest MissionState received (whatever its mission_id); m.known is set to true.
  void set_mission(MissionView m);
  // e.error_m is ignored: snapshot() computes it against the truth.
  void set_estimate(const std::string& gd_id, const std::string& algorithm, EstimateView e);
  // Replaces the drone's view: the latest pose wins. Also extends the drone's track and, once the
  // mission's path is known, its progress along it (progress.hpp); d.track and d.progress_* are
  // ignored.
  void set_drone(DroneView d);
  // A RangeSample of this GD: keeps the newest stamp (GdView::last_range_ns).
  void set_range(const std::string& gd_id, int64_t stamp_ns);
  void set_service(ServiceView s);
  // Marks a known service alive or not (instance state changes that carry no data); unknown ids
  // are ignored.
  void set_service_alive(const std::string& service, bool alive);

  // A finalized snapshot (snapshot.hpp) stamped taken_ns.
  Snapshot snapshot(int64_t taken_ns) const;

 private:
  MissionView mission_;
  std::map<std::string, GdView, NaturalLess> gds_;
  std::map<std::string, DroneView, NaturalLess> drones_;
  std::map<std::string, PathProgress, NaturalLess> progress_;  // per drone, for mission_'s path
  std::map<std::string, ServiceView, NaturalLess> services_;
  // restrict_to()
  bool admits(const std::string& gd_id, const std::string* algorithm);
  bool restricted_ = false;
  std::set<std::string> allowed_gds_, allowed_algorithms_;
  std::set<std::string> ignored_gds_, ignored_algorithms_;
  uint64_t ignored_samples_ = 0;
};

// The GDs that count: those known from GroundTruth.
size_t truth_gd_count(const Snapshot& s);

// Whether the mission is complete: MissionState phase is done, at least one GD is known from
// GroundTruth (and at least mission.gd_count of them when that is set), and every such GD has, for
// every algorithm seen plus the primary one, an estimate that is settled (final or failed).
// Including the primary means a run without the primary algorithm's estimates never completes.
bool is_complete(const Snapshot& s, const std::string& primary);

// Every GD known from GroundTruth (at least one) has a final estimate by the primary algorithm.
bool all_localized(const Snapshot& s, const std::string& primary);

inline constexpr int kExitAllLocalized = 0;
inline constexpr int kExitNotAllLocalized = 1;
inline constexpr int kExitTimeout = 2;

// 2 when timed out, else 0 when all_localized(), else 1.
int exit_status(const Snapshot& s, const std::string& primary, bool timed_out);

// Ranges published so far, from the services' counters: the sum of the "out" counters of the
// services of kind "gateway-uwb"; nullopt when there is no such service or counter.
std::optional<uint64_t> ranges_counted(const Snapshot& s);

// One line (no newline) for stderr while waiting, e.g.
// "phase flying | drone1 (12.3, -4.5, 21.0) ok | ranges 1234 | 10 GDs: lsq 3 final 2 prov"
std::string progress_line(const Snapshot& s, const std::string& primary);

enum class Mode { kLive, kOnce, kUntilComplete };
enum class Decision { kContinue, kFinished, kTimedOut };

// When each mode stops, on a monotonic clock in nanoseconds:
// - kLive: never (only a signal ends it).
// - kOnce: finished once settle_s has passed since start (time for discovery and the
//   transient-local backlog).
// - kUntilComplete: finished as soon as is_complete(); timed out once timeout_s has passed.
class RunPolicy {
 public:
  RunPolicy(Mode mode, int64_t start_ns, double settle_s, double timeout_s, std::string primary);
  Decision decide(int64_t now_ns, const Snapshot& s) const;
  Mode mode() const { return mode_; }

 private:
  Mode mode_;
  int64_t start_ns_;
  int64_t settle_ns_;
  int64_t timeout_ns_;
  std::string primary_;
};

}  // namespace uavloc::dashboard
