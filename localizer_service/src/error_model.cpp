#include "uavloc/localization/error_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace uavloc::localization {
namespace {

struct Row {
  double alpha_deg;
  std::array<double, 4> p;  // sub-urban, urban, dense, high-rise
};
// The paper's Table "line of sight probabilities P(LoS) in different environments".
constexpr std::array<Row, 5> kTable{{{20.0, {1.00, 0.40, 0.20, 0.00}},
                                     {26.5, {1.00, 0.75, 0.30, 0.05}},
                                     {45.0, {1.00, 0.97, 0.85, 0.30}},
                                     {60.0, {1.00, 1.00, 1.00, 0.60}},
                                     {80.0, {1.00, 1.00, 1.00, 1.00}}}};
constexpr std::array<std::array<double, 2>, 4> kSigmoid{{{4.88, 0.43}, {9.61, 0.16}, {12.08, 0.11}, {27.23, 0.08}}};

double sigmoid(double a_deg, size_t k) {
  return 1.0 / (1.0 + kSigmoid[k][0] * std::exp(-kSigmoid[k][1] * (a_deg - kSigmoid[k][0])));
}

double raw_probability(double elevation_deg, size_t k) {
  const double a = std::clamp(elevation_deg, 0.0, 90.0);
  if (a >= kTable.back().alpha_deg) return kTable.back().p[k];
  if (a < kTable.front().alpha_deg) {
    return kTable.front().p[k] * sigmoid(a, k) / sigmoid(kTable.front().alpha_deg, k);
  }
  for (size_t i = 1; i < kTable.size(); ++i) {
    if (a <= kTable[i].alpha_deg) {
      const double t = (a - kTable[i - 1].alpha_deg) / (kTable[i].alpha_deg - kTable[i - 1].alpha_deg);
      return kTable[i - 1].p[k] + t * (kTable[i].p[k] - kTable[i - 1].p[k]);
    }
  }
  return 1.0;
}

}  // namespace

double los_probability(double elevation_deg, Environment env) {
  if (env == Environment::kOpen) return 1.0;
  // A more crowded environment never has more LoS than a less crowded one: below 20 deg the
  // sigmoids alone would cross (sub-urban's falls fastest), so each class is capped by the previous.
  double p = 1.0;
  for (size_t k = 0; k <= static_cast<size_t>(env) - 1; ++k) p = std::min(p, raw_probability(elevation_deg, k));
  return p;
}

}  // namespace uavloc::localization
