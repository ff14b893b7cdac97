#include "uavloc/localization/time_offset.hpp"

#include <cmath>
#include <vector>

#include "uavloc/localization/lsq.hpp"

namespace uavloc::localization {

Measurement retimed(const Measurement& m, double dt_s, double gd_z_m) {
  Measurement r = m;
  r.waypoint_m = m.waypoint_m + m.velocity_mps * dt_s;
  r.ground_m = ground_distance_m(r.slant_m, r.waypoint_m.z(), gd_z_m);
  return r;
}

std::optional<TimeOffset> estimate_time_offset(std::span<const GdMeasurements> gds,
                                               double search_s, double step_s) {
  std::vector<const GdMeasurements*> used;
  bool moving = false;
  for (const GdMeasurements& g : gds) {
    if (localized(lsq(g.measurements, g.params))) used.push_back(&g);
    for (const Measurement& m : g.measurements) moving = moving || m.velocity_mps.norm() > 0;
  }
  if (used.empty() || !moving || !(step_s > 0)) return std::nullopt;
  std::vector<Measurement> buf;
  auto rss = [&](double dt) {
    double total = 0;
    for (const GdMeasurements* g : used) {
      buf.clear();
      for (const Measurement& m : g->measurements) buf.push_back(retimed(m, dt, g->params.gd_height_m));
      const Result r = lsq(buf, g->params);
      if (const auto* e = std::get_if<Estimate>(&r)) {
        total += e->rms_residual_m * e->rms_residual_m * static_cast<double>(e->measurements_used);
      } else {
        return std::numeric_limits<double>::infinity();
      }
    }
    return total;
  };
  const int n = static_cast<int>(std::floor(search_s / step_s));
  std::vector<double> c;
  int best = 0;
  for (int i = -n; i <= n; ++i) {
    c.push_back(rss(i * step_s));
    if (c.back() < c[static_cast<size_t>(best)]) best = static_cast<int>(c.size()) - 1;
  }
  TimeOffset out;
  out.gds = used.size();
  out.rss_at_zero_m2 = c[static_cast<size_t>(n)];
  double dt = (best - n) * step_s;
  out.rss_m2 = c[static_cast<size_t>(best)];
  if (best > 0 && best + 1 < static_cast<int>(c.size())) {
    const double y0 = c[static_cast<size_t>(best - 1)], y1 = c[static_cast<size_t>(best)],
                 y2 = c[static_cast<size_t>(best + 1)];
    const double den = y0 - 2 * y1 + y2;
    if (den > 0 && std::isfinite(den)) {
      const double shift = 0.5 * (y0 - y2) / den;  // in steps, within [-0.5, 0.5]
      const double refined = dt + shift * step_s;
      const double r = rss(refined);
      if (r <= out.rss_m2) {
        dt = refined;
        out.rss_m2 = r;
      }
    }
  }
  out.offset_s = dt;
  return out;
}

}  // namespace uavloc::localization
