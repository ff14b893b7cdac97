#pragma once
// The paper's static experiments (its Fig. 8 a-d): the drone's antenna on a pole at altitude h
// above the GD's antenna and at ground distance d from it; slant distances are measured with one
// error source at a time (instrumental, rolling, altitude), then all combined. Each slant s' is
// projected on the ground as sqrt(s'^2 - h^2) with the nominal h and compared with d: the
// experimental ground error. The theoretical error is the paper's Eq. (Ed) restricted to the
// active sources: gamma_d + gamma_h h / d + eps_s sqrt(1 + h^2 / d^2). Samples of the GPS and
// barometer are taken far apart compared with their correlation times (independent draws from the
// stationary distribution), as the paper's 30+ measurements per point are. Pure.
#include <string>
#include <vector>

#include "uavloc/sim/error_sources.hpp"

namespace uavloc::sim {

enum class StaticSource { kInstrumental, kRolling, kAltitude, kCombined };
const char* to_string(StaticSource s);

struct StaticPoint {
  StaticSource source;
  double h_m, d_m;
  double theoretical_m;    // Eq. (Ed) for the active sources
  double mean_m, p95_m;    // experimental ground error: mean and 95th percentile of |d' - d|
  double within_fraction;  // samples with |d' - d| <= theoretical
  int samples;
};

double theoretical_ground_error(StaticSource s, double h_m, double d_m, const ErrorParams& p);

// One point: `samples` slant measurements with the given source(s) active.
StaticPoint run_static_point(StaticSource s, double h_m, double d_m, const ErrorParams& p, int samples, Rng& rng);

// Every source at every distance, in that order (the Fig. 8 series).
std::vector<StaticPoint> run_static_experiment(double h_m, const std::vector<double>& d_m, const ErrorParams& p,
                                               int samples, uint64_t seed);

std::string format_static_table(const std::vector<StaticPoint>& pts);

}  // namespace uavloc::sim
