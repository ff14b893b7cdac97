#pragma once
// The UWB-to-pose time offset, estimated from the data (beyond the paper).
//
// A range stamped t was really measured at t + dt (dt < 0: the stamp is late, e.g. an unaccounted
// UART/PANS latency). Re-timing a measurement by dt moves its waypoint by velocity * dt (the
// velocity between its bracketing poses), so the offset is visible in the fits: on a boustrophedon
// the drone flies adjacent scans in opposite directions, and a wrong dt shifts their waypoints in
// opposite directions, inflating every GD's residuals. estimate_time_offset() returns the dt that
// minimises the sum over all GDs of the lsq residual sum of squares: a grid over [-search, +search]
// then a parabola through the best grid point and its neighbours.
#include <optional>
#include <span>
#include <vector>

#include "uavloc/localization/algorithm.hpp"

namespace uavloc::localization {

// m re-timed by dt_s: waypoint + velocity * dt, ground distance recomputed for a GD at gd_z_m.
Measurement retimed(const Measurement& m, double dt_s, double gd_z_m);

struct GdMeasurements {
  std::span<const Measurement> measurements;
  AlgorithmParams params;  // with the GD's height
};

struct TimeOffset {
  double offset_s = 0;      // add to the range stamps (dt above)
  double rss_m2 = 0;        // the summed residuals at the offset
  double rss_at_zero_m2 = 0;
  size_t gds = 0;           // GDs that took part (lsq localized them at dt = 0)
};

// nullopt when no GD is localizable or no measurement has a velocity. step_s: the grid step.
std::optional<TimeOffset> estimate_time_offset(std::span<const GdMeasurements> gds,
                                               double search_s = 0.5, double step_s = 0.025);

}  // namespace uavloc::localization
