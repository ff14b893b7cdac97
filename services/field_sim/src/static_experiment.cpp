#include "uavloc/sim/static_experiment.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace uavloc::sim {

const char* to_string(StaticSource s) {
  switch (s) {
    case StaticSource::kInstrumental: return "instrumental";
    case StaticSource::kRolling: return "rolling";
    case StaticSource::kAltitude: return "altitude";
    case StaticSource::kCombined: return "combined";
  }
  return "?";
}

namespace {
bool uses(StaticSource s, StaticSource part) { return s == part || s == StaticSource::kCombined; }
}  // namespace

double theoretical_ground_error(StaticSource s, double h_m, double d_m, const ErrorParams& p) {
  double e = 0;
  if (uses(s, StaticSource::kRolling)) e += p.eff_gamma_d();
  if (uses(s, StaticSource::kAltitude)) e += p.eff_gamma_h() * h_m / d_m;
  if (uses(s, StaticSource::kInstrumental)) e += p.eff_eps_s() * std::sqrt(1 + h_m * h_m / (d_m * d_m));
  return e;
}

StaticPoint run_static_point(StaticSource s, double h_m, double d_m, const ErrorParams& p, int samples, Rng& rng) {
  const double sd = sigma_2d_95(p.eff_gamma_d()), sh = sigma_1d_95(p.eff_gamma_h());
  const TruncatedGaussian uwb(p.eff_eps_s() / 2, p.eff_eps_s());
  std::vector<double> err;
  err.reserve(static_cast<size_t>(samples));
  const double bound = theoretical_ground_error(s, h_m, d_m, p);
  int within = 0;
  for (int i = 0; i < samples; ++i) {
    // Fixed draw order: x, y, z, UWB (all drawn, the inactive ones discarded).
    std::normal_distribution<double> n(0, 1);
    const double ex = n(rng) * sd, ey = n(rng) * sd, ez = n(rng) * sh;
    const double es = p.mode == NoiseMode::kWhite ? n(rng) * p.eff_eps_s() / 2 : uwb.draw(rng);
    const bool roll = uses(s, StaticSource::kRolling), alt = uses(s, StaticSource::kAltitude),
               ins = uses(s, StaticSource::kInstrumental);
    // GD at (d, 0, 0), antenna nominally at (0, 0, h).
    const double ax = roll ? ex : 0, ay = roll ? ey : 0, az = h_m + (alt ? ez : 0);
    const double slant = std::sqrt((d_m - ax) * (d_m - ax) + ay * ay + az * az) + (ins ? es : 0);
    const double ground = std::sqrt(std::max(0.0, slant * slant - h_m * h_m));
    const double e = std::abs(ground - d_m);
    err.push_back(e);
    within += e <= bound;
  }
  std::vector<double> sorted = err;
  std::sort(sorted.begin(), sorted.end());
  double mean = 0;
  for (double e : err) mean += e;
  StaticPoint pt{};
  pt.source = s;
  pt.h_m = h_m;
  pt.d_m = d_m;
  pt.theoretical_m = bound;
  pt.samples = samples;
  pt.mean_m = samples > 0 ? mean / samples : 0;
  pt.p95_m = samples > 0 ? sorted[static_cast<size_t>(std::ceil(0.95 * samples)) - 1] : 0;
  pt.within_fraction = samples > 0 ? static_cast<double>(within) / samples : 0;
  return pt;
}

std::vector<StaticPoint> run_static_experiment(double h_m, const std::vector<double>& d_m, const ErrorParams& p,
                                               int samples, uint64_t seed) {
  std::vector<StaticPoint> out;
  Rng rng = make_stream(seed, 0);
  for (auto s : {StaticSource::kInstrumental, StaticSource::kRolling, StaticSource::kAltitude, StaticSource::kCombined}) {
    for (double d : d_m) out.push_back(run_static_point(s, h_m, d, p, samples, rng));
  }
  return out;
}

std::string format_static_table(const std::vector<StaticPoint>& pts) {
  std::string out = "source        h [m]  d [m]  E_d theory [m]  mean exp [m]  p95 exp [m]  within bound\n";
  char line[160];
  for (const auto& p : pts) {
    std::snprintf(line, sizeof line, "%-12s  %5.1f  %5.1f  %14.3f  %12.3f  %11.3f  %11.1f%%\n", to_string(p.source),
                  p.h_m, p.d_m, p.theoretical_m, p.mean_m, p.p95_m, 100 * p.within_fraction);
    out += line;
  }
  return out;
}

}  // namespace uavloc::sim
