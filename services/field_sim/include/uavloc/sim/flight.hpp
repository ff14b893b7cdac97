#pragma once
// One drone's simulated flight as a stream of timed events on the flight clock (seconds since the
// drone started streaming on the ground at the launch point: since takeoff when ground_dwell_s is
// 0), with no I/O and no wall clock: poses every Iw / speed (true position, its error, whether the
// MAVLink link is down), and PANS epoch lines at the epoch rate, each delivered the UART latency
// after its epoch, ranging at most max_anchors GDs taken round robin through the A2G link model.
// Timeline: ground_dwell_s standing at the launch point, the path (takeoff climb, scans, return,
// descent), ground_dwell_s standing again; poses and epochs go on throughout.
//
// Each GD's module has a constant range offset (link.anchor_bias_m: uniform in +-anchor_bias_m,
// drawn from its own sub-stream of the seed keyed by the GD's UWB address and not by the drone, so
// every drone of a mission sees the same offset for a GD, whatever the GDs' order).
//
// Determinism: events come out in flight-time order (poses before epochs before deliveries at the
// same instant) and each draws its random numbers from per-source streams of the seed (GPS, baro,
// UWB/link, and the mismatch suite's own), so the whole stream is a function of (settings, GDs,
// seed, drone index) alone; the executable only decides WHEN to send each event. Not thread-safe.
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "uavloc/sim/sim_settings.hpp"
#include "uwb_tag.hpp"

namespace uavloc::sim {

struct FlightGd {
  std::string id;
  uint16_t address;
  Eigen::Vector3d pos;
};

struct FlightEvent {
  enum class Kind { kPose, kUwbLine };
  Kind kind = Kind::kPose;
  double t_s = 0;
  // kPose:
  Eigen::Vector3d truth = Eigen::Vector3d::Zero();
  Eigen::Vector3d error = Eigen::Vector3d::Zero();  // rolling x, y and altitude z; reported = truth + error
  Eigen::Vector3d vel_enu_mps = Eigen::Vector3d::Zero();
  bool mavlink_lost = false;
  // kUwbLine: the epoch's ranges (epoch time = t_s - UART latency).
  std::vector<AnchorRange> ranges;
};

struct FlightStats {
  uint64_t poses = 0, poses_lost = 0, epochs = 0, ranges = 0, nlos = 0, dropouts = 0, out_of_range = 0;
  std::vector<uint64_t> ranges_per_gd;  // in GD order
};

class Flight {
 public:
  // `path` is this drone's share (split_area); the settings' errors, link and PANS apply.
  Flight(const SimSettings& s, const MissionPath& path, std::vector<FlightGd> gds, uint64_t seed,
         unsigned drone_index = 0);

  std::optional<FlightEvent> next();  // nullopt once the drone's last ground pose and all lines left
  // The whole timeline: the path's time plus the two ground dwells.
  double duration_s() const { return timeline_.duration_s() + 2 * dwell_s_; }
  double takeoff_s() const { return dwell_s_; }
  double touchdown_s() const { return dwell_s_ + timeline_.duration_s(); }
  const FlightStats& stats() const { return stats_; }
  Eigen::Vector3d true_position(double t_s) const { return path_.at(timeline_.s_at(t_s - dwell_s_)); }
  // The constant range offset of GD i's module (0 unless link.anchor_bias_m > 0).
  double anchor_offset_m(size_t i) const { return anchor_offset_m_[i]; }
  const PositionErrors& errors() const { return errors_; }

 private:
  bool link_lost(double t_s) const;
  std::vector<AnchorRange> epoch(double t_s);

  SimSettings s_;
  MissionPath path_;
  PathTimeline timeline_;
  std::vector<FlightGd> gds_;
  double dwell_s_;
  std::vector<double> anchor_offset_m_;  // per GD
  PositionErrors errors_;
  RangeModel link_;
  Rng uwb_rng_;
  double dt_pose_s_, dt_epoch_s_, latency_s_;
  uint64_t k_pose_ = 0, k_epoch_ = 0;
  bool poses_done_ = false, epochs_done_ = false;
  size_t rr_ = 0;  // the GD the next epoch starts from
  std::deque<FlightEvent> pending_;  // UWB lines waiting for their UART delivery
  FlightStats stats_;
};

}  // namespace uavloc::sim
