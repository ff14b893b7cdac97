#include "uavloc/dashboard/csv.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace uavloc::dashboard {

namespace {

std::string fixed(double v, int prec) {
  if (!std::isfinite(v)) return {};
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v);
  return buf;
}

std::string stamp(int64_t ns) { return ns == 0 ? std::string() : std::to_string(ns); }

}  // namespace

std::string csv_field(std::string_view v) {
  if (v.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(v);
  std::string out = "\"";
  for (char c : v) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string render_csv(const Snapshot& s, const std::string& primary) {
  std::vector<std::string> algorithms = s.algorithms();
  if (std::find(algorithms.begin(), algorithms.end(), primary) == algorithms.end()) {
    algorithms.push_back(primary);
    std::sort(algorithms.begin(), algorithms.end());
  }
  std::string out =
      "gd_id,truth_x_m,truth_y_m,truth_z_m,algorithm,primary,status,x_m,y_m,error_m,bound_m,n,"
      "cov_xx_m2,cov_xy_m2,cov_yy_m2,stamp_ns,last_range_ns,reason\n";
  for (const GdView& gd : s.gds) {
    for (const std::string& alg : algorithms) {
      std::vector<std::string> f;
      f.push_back(csv_field(gd.gd_id));
      f.push_back(gd.truth_known ? fixed(gd.truth_x_m, 3) : "");
      f.push_back(gd.truth_known ? fixed(gd.truth_y_m, 3) : "");
      f.push_back(gd.truth_known ? fixed(gd.truth_z_m, 3) : "");
      f.push_back(csv_field(alg));
      f.push_back(alg == primary ? "1" : "0");
      const auto it = gd.estimates.find(alg);
      if (it == gd.estimates.end()) {
        f.push_back("none");
        for (int i = 0; i < 9; ++i) f.emplace_back();
        f.push_back(stamp(gd.last_range_ns));
        f.emplace_back();
      } else {
        const EstimateView& e = it->second;
        f.emplace_back(to_string(e.status));
        f.push_back(fixed(e.x_m, 3));
        f.push_back(fixed(e.y_m, 3));
        f.push_back(fixed(e.error_m, 3));
        f.push_back(fixed(e.bound_m, 3));
        f.push_back(std::to_string(e.n));
        f.push_back(fixed(e.cov_xx_m2, 6));
        f.push_back(fixed(e.cov_xy_m2, 6));
        f.push_back(fixed(e.cov_yy_m2, 6));
        f.push_back(stamp(e.stamp_ns));
        f.push_back(stamp(gd.last_range_ns));
        f.push_back(csv_field(e.reason));
      }
      for (size_t i = 0; i < f.size(); ++i) {
        if (i > 0) out += ',';
        out += f[i];
      }
      out += '\n';
    }
  }
  return out;
}

}  // namespace uavloc::dashboard
