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
// - Time: every decision uses the stamps, except the pending timeout, which is measured from the
//   range's arrival on the injected Clock (so a replay played as fast as possible behaves like
//   the live run). The associator never reads the wall clock itself.
// Thread-safety: none; use from one thread (the service loop).
#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "uavloc/localization/types.hpp"
#include "uavloc/runtime/clock.hpp"

namespace uavloc::localization {

enum class RejectReason { kBadSlant, kUnknownGd, kTooOld, kPoseGap, kUnusablePose, kNoPose };
inline constexpr size_t kRejectReasonCount = 6;

// "bad_slant", "unknown_gd", "too_old", "pose_gap", "unusable_pose", "no_pose" (used in counter
// names: rejected_<name>).
std::string_view to_string(RejectReason r);

struct AssociatorParams {
  double latency_s = 0;            // subtracted from the range stamp before the pose lookup
  double max_pose_gap_s = 0.5;     // localizer.max_pose_gap_s
  double pose_buffer_s = 600;      // localizer.pose_buffer_s
  double pending_timeout_s = 5;    // a range waits at most this long (Clock time) for a pose
  size_t max_pending = 100000;     // per drone; bounds memory when a drone's poses never come
};

struct AssociatorStats {
  uint64_t poses = 0;
  uint64_t ranges = 0;
  uint64_t measurements = 0;
  std::array<uint64_t, kRejectReasonCount> rejected{};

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
  };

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
