// bench_localization: time per algorithm per GD for N measurements (prints figures, asserts
// nothing). usage: bench_localization [N ...] (default 50 200 1000 5000).
// Measurements: the scan pattern (Iw = 1 m) around one GD, N(0, 5 cm) slant noise; N measurements
// are taken from a pattern dense enough to give them (step shrunk as needed).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "scan_fixture.hpp"
#include "uavloc/localization/algorithm.hpp"
#include "uavloc/localization/drift.hpp"

using namespace uavloc::localization;

int main(int argc, char** argv) {
  std::vector<size_t> sizes;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::puts("bench_localization [N ...]: microseconds per call of every registered algorithm "
                "for one GD with N measurements (default N: 50 200 1000 5000)");
      return 0;
    }
    char* end = nullptr;
    const long n = std::strtol(a.c_str(), &end, 10);
    if (!end || *end || n < 3) {
      std::fprintf(stderr, "bench_localization: '%s' is not a measurement count >= 3\n", a.c_str());
      return 2;
    }
    sizes.push_back(static_cast<size_t>(n));
  }
  if (sizes.empty()) sizes = {50, 200, 1000, 5000};
  const Eigen::Vector3d gd(30, 0, 1);
  AlgorithmParams p;
  p.gamma_d_m = 0.8;
  p.gamma_h_m = 0.15;
  std::printf("%-8s", "N");
  for (const auto& a : algorithms()) std::printf(" %10s", std::string(a.name).c_str());
  std::printf("   (microseconds per GD, median of repeats)\n");
  for (size_t n : sizes) {
    // Shrink the waypoint step until the pattern within 40 m yields at least n measurements.
    uavloc::localization::testing::ScanPlan plan;
    std::vector<Measurement> ms;
    for (double step = 1; step > 1e-3; step /= 2) {
      plan.step_m = step;
      ms = uavloc::localization::testing::measure(
          uavloc::localization::testing::scan_waypoints(plan), gd, 40, 0.05, 1);
      if (ms.size() >= n) break;
    }
    // Keep n spread over the whole flight (every k-th).
    std::vector<Measurement> sel;
    const double stride = static_cast<double>(ms.size()) / static_cast<double>(n);
    for (size_t i = 0; i < n && static_cast<size_t>(i * stride) < ms.size(); ++i)
      sel.push_back(ms[static_cast<size_t>(i * stride)]);
    std::printf("%-8zu", sel.size());
    for (const auto& a : algorithms()) {
      std::vector<double> us;
      const int reps = sel.size() > 2000 ? 5 : 21;
      for (int r = 0; r < reps; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        const Result res = a.fn(sel, p);
        const auto t1 = std::chrono::steady_clock::now();
        if (r == 0 && !localized(res)) std::fprintf(stderr, "%s: %s\n", std::string(a.name).c_str(),
                                                    std::get<NotLocalized>(res).reason.c_str());
        us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      }
      std::sort(us.begin(), us.end());
      std::printf(" %10.1f", us[us.size() / 2]);
    }
    std::printf("\n");
  }

  // The joint drift estimate (drift.hpp) over the paper's ten GDs heard within 40 m along the whole
  // scan pattern (a pose every 0.1 s, 10 m/s): what the localizer runs before robust's finals and
  // at most every provisional period while flying.
  {
    const auto waypoints = uavloc::localization::testing::scan_waypoints();
    std::vector<std::vector<Measurement>> per_gd;
    for (const auto& g : uavloc::localization::testing::paper_gds())
      per_gd.push_back(uavloc::localization::testing::measure(waypoints, g, 40, 0.05, 1));
    std::vector<GdMeasurementsRef> refs;
    size_t total = 0;
    AlgorithmParams dp = p;
    dp.robust_min_d_over_h = 1;
    for (size_t j = 0; j < per_gd.size(); ++j) {
      for (auto& m : per_gd[j]) m.gd_id = "GD" + std::to_string(j + 1);
      refs.push_back({per_gd[j].front().gd_id, per_gd[j], dp});
      total += per_gd[j].size();
    }
    DriftParams drift;
    std::vector<double> ms;
    size_t knots = 0;
    for (int r = 0; r < 7; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      const auto track = estimate_drift(refs, drift);
      const auto t1 = std::chrono::steady_clock::now();
      if (track && r == 0) knots = track->drones.begin()->second.knots.size();
      ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    std::sort(ms.begin(), ms.end());
    std::printf("\njoint drift estimate: 10 GDs, %zu measurements, %zu knots: %.1f ms (median of 7)\n",
                total, knots, ms[ms.size() / 2]);
  }
  return 0;
}
