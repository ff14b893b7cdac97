#pragma once
// Association: pairs each range with the drone's position at the range's time.
//
// Contract:
// - One pose buffer per drone, sorted by stamp. Poses mostly arrive in stamp order; an
//   out-of-order pose is inserted in place, a pose with an already-buffered stamp replaces it.
// - A range at time t = stamp_ns - latency_s is paired with the pose linearly interpolated between
//   the two buffered poses bracketing t (a pose exactly at t is used as is). Never extrapolated: a
//   range newer than the drone's newest pose is PENDING until a pose at or after t arrives.
// - Rejected, and counted per RejectReason, when: the slant is not finite or <= 0 (kBadSlant); the
//   GD is not configured (kUnknownGd); t is before the oldest buffered pose, i.e. older than the
//   buffer (kTooOld); the bracketing poses are more than max_pose_gap_s apart (kPoseGap); either
//   bracketing pose is unusable (kUnusablePose); it stayed pending longer than pending_timeout_s
//   (kNoPose: no pose for that drone at or after t arrived in time), or it was the oldest pending
//   range of a drone whose pending queue exceeded max_pending (also kNoPose).
// - The buffer holds the poses of the last pose_buffer_s before the drone's newest pose (plus the
//   one pose just before that window, so that a range at the window's start can be bracketed).
// - Plausibility (issue 15): a range longer than max_slant_m (the UWB radio's range) is rejected
//   (kImplausibleSlant); a range or pose stamped more than max_future_s after the Clock's now
//   comes from the future (kFromFuture; a pose in 2100 would otherwise prune every real pose);
//   a usable pose outside the operating area (the mission area grown by the radio's range: from
//   farther nothing can be heard) or implying more than max_speed_mps from the drone's previous
//   usable pose is refused (PoseReject), so a jump is never a waypoint. Three consecutive refused
//   jumps consistent with each other are the drone's true position after all (a GPS re-fix): they
//   are accepted, the first of them unusable so that no range is interpolated across the jump.
// - Time: every decision uses the stamps, except the pending timeout, which is measured from the
//   range's arrival on the injected Clock (so a replay played as fast as possible behaves like
//   the live run). The associator never reads the wall clock itself.
// Thread-safety: none; use from one thread (the service loop).
#include <array>
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "uavloc/localization/types.hpp"
#include "uavloc/runtime/clock.hpp"

namespace uavloc::localization {

enum class RejectReason {
  kBadSlant, kUnknownGd, kTooOld, kPoseGap, kUnusablePose, kNoPose, kImplausibleSlant, kFromFuture
};
inline constexpr size_t kRejectReasonCount = 8;

// "bad_slant", "unknown_gd", "too_old", "pose_gap", "unusable_pose", "no_pose",
// "implausible_slant", "from_future" (used in counter names: rejected_<name>).
std::string_view to_string(RejectReason r);

// Why a pose was refused: "from_future", "out_of_area", "jump" (counters pose_rejected_<name>).
enum class PoseReject { kFromFuture, kOutOfArea, kJump };
inline constexpr size_t kPoseRejectCount = 3;
std::string_view to_string(PoseReject r);

struct AssociatorParams {
  double latency_s = 0;            // subtracted from the range stamp before the pose lookup
  double max_pose_gap_s = 0.5;     // localizer.max_pose_gap_s
  double pose_buffer_s = 600;      // localizer.pose_buffer_s
  double pending_timeout_s = 5;    // a range waits at most this long (Clock time) for a pose
  size_t max_pending = 100000;     // per drone; bounds memory when a drone's poses never come
  // Plausibility (defaults: no limit).
  double max_slant_m = std::numeric_limits<double>::infinity();     // drone.uwb_max_range_m
  double max_future_s = std::numeric_limits<double>::infinity();    // stamps ahead of the Clock
  double max_speed_mps = std::numeric_limits<double>::infinity();   // drone.max_speed_mps (station time)
  double pose_noise_m = 0;  // allowance for the GPS noise between two poses (5 sigma of their difference)
  // Operating area (x_min, y_min, x_max, y_max) in ENU m; empty (min > max): none.
  double area_x_min_m = 1, area_y_min_m = 1, area_x_max_m = 0, area_y_max_m = 0;
};

struct AssociatorStats {
  uint64_t poses = 0;
  uint64_t ranges = 0;
  uint64_t measurements = 0;
  std::array<uint64_t, kRejectReasonCount> rejected{};
  std::array<uint64_t, kPoseRejectCount> poses_rejected{};

  uint64_t rejected_by(RejectReason r) const { return rejected[static_cast<size_t>(r)]; }
  uint64_t rejected_total() const;
};

// What happened to one offered range.
struct RangeOutcome {
  std::optional<Measurement> measurement;  // associated now
  std::optional<RejectReason> rejected;    // rejected now
  bool pending() const { return !measurement && !rejected; }
};

class Associator {
 public:
  // gd_heights_m: antenna height of every configured GD, by id (config::gd_height_m). The clock
  // must outlive the associator.
  Associator(AssociatorParams params, std::map<std::string, double> gd_heights_m,
             const Clock& clock);

  // Adds a pose; returns the pending ranges of that drone it resolved into measurements (the
  // resolved ranges it rejected are counted in stats()).
  std::vector<Measurement> add_pose(const std::string& drone_id, const Pose& pose);

  RangeOutcome add_range(const Range& range);

  // Rejects (kNoPose) the pending ranges that waited longer than pending_timeout_s; returns how
  // many it rejected. Call periodically.
  size_t expire();

  const AssociatorStats& stats() const { return stats_; }
  size_t pending() const;
  const AssociatorParams& params() const { return params_; }

 private:
  struct Pending {
    Range range;
    int64_t t_ns;        // lookup time: stamp - latency
    int64_t arrival_ns;  // Clock time of arrival
  };
  struct Drone {
    std::deque<Pose> poses;                // sorted by stamp_ns
    std::multimap<int64_t, Pending> pending;  // by t_ns
    std::vector<Pose> jumps;               // consecutive refused jumps, newest last
  };

  // Why a pose must be refused, if it must (may accept the drone's jump candidates instead).
  std::optional<PoseReject> check_pose(Drone& d, const Pose& pose);
  void insert_pose(Drone& d, const Pose& pose);

  // Associates a range at t against the drone's buffer, which must contain a pose at or after t.
  RangeOutcome resolve(const Drone& d, const Range& r, int64_t t_ns);
  void reject(RejectReason r) { ++stats_.rejected[static_cast<size_t>(r)]; }
  void prune(Drone& d) const;

  AssociatorParams params_;
  std::map<std::string, double> gd_heights_m_;
  const Clock& clock_;
  std::map<std::string, Drone, std::less<>> drones_;
  AssociatorStats stats_;
};

}  // namespace uavloc::localization
