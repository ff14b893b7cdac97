#include "uavloc/dashboard/summary.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace uavloc::dashboard {

double percentile_nearest_rank(std::vector<double> values, double p) {
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const double n = static_cast<double>(values.size());
  // p * n first: exact for integral p and n, so ceil() sees 19 and not 19.000000000000004.
  auto rank = static_cast<size_t>(std::ceil(p * n / 100.0));
  rank = std::clamp<size_t>(rank, 1, values.size());
  return values[rank - 1];
}

double median(std::vector<double> values) {
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : (values[n / 2 - 1] + values[n / 2]) / 2.0;
}

AlgorithmSummary summarize(const Snapshot& s, const std::string& algorithm) {
  AlgorithmSummary out;
  out.gd_count = s.gds.size();
  std::vector<double> errors;
  for (const auto& gd : s.gds) {
    const auto it = gd.estimates.find(algorithm);
    if (it == gd.estimates.end()) continue;
    const EstimateView& e = it->second;
    if (e.status == EstimateStatus::kFailed) ++out.failed_count;
    if (!is_localized(e.status)) continue;
    ++out.localized;
    if (e.status == EstimateStatus::kFinal) ++out.final_count;
    if (std::isfinite(e.error_m)) errors.push_back(e.error_m);
  }
  out.evaluated = errors.size();
  if (!errors.empty()) {
    out.mean_error_m =
        std::accumulate(errors.begin(), errors.end(), 0.0) / static_cast<double>(errors.size());
    out.max_error_m = *std::max_element(errors.begin(), errors.end());
    out.median_error_m = median(errors);
    out.p95_error_m = percentile_nearest_rank(errors, 95.0);
  }
  return out;
}

std::map<std::string, AlgorithmSummary> summarize_all(const Snapshot& s) {
  std::map<std::string, AlgorithmSummary> out;
  for (const auto& alg : s.algorithms()) out.emplace(alg, summarize(s, alg));
  return out;
}

}  // namespace uavloc::dashboard
