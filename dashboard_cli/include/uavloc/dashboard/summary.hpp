#pragma once
// Per-algorithm error statistics over a Snapshot.
#include <map>
#include <string>
#include <vector>

#include "uavloc/dashboard/snapshot.hpp"

namespace uavloc::dashboard {

struct AlgorithmSummary {
  size_t gd_count = 0;   // GDs in the snapshot
  size_t localized = 0;  // GDs whose estimate by this algorithm is provisional or final
  size_t final_count = 0;   // ... of which final
  size_t failed_count = 0;  // GDs whose estimate by this algorithm failed
  size_t evaluated = 0;  // localized GDs with a finite error_m (truth known): the statistics' set
  // Over the evaluated GDs; NaN when there are none.
  double mean_error_m = kNaN;
  double median_error_m = kNaN;  // mean of the two middle values for an even count
  double p95_error_m = kNaN;     // nearest rank, see percentile_nearest_rank()
  double max_error_m = kNaN;
};

// The p-th percentile (0 < p <= 100) by the nearest-rank method: the value of rank
// ceil(p/100 * n) in ascending order (1-based), so it is always one of the values. NaN for no
// values.
double percentile_nearest_rank(std::vector<double> values, double p);
// Median (the mean of the two middle values for an even count); NaN for no values.
double median(std::vector<double> values);

AlgorithmSummary summarize(const Snapshot& s, const std::string& algorithm);
// One entry per algorithm in s.algorithms().
std::map<std::string, AlgorithmSummary> summarize_all(const Snapshot& s);

}  // namespace uavloc::dashboard
