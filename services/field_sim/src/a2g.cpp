#include "uavloc/sim/a2g.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace uavloc::sim {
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
// Al-Hourani et al.'s sigmoid parameters (A, B) per environment, same order.
constexpr std::array<std::array<double, 2>, 4> kSigmoid{{{4.88, 0.43}, {9.61, 0.16}, {12.08, 0.11}, {27.23, 0.08}}};

double sigmoid(double a_deg, size_t k) {
  return 1.0 / (1.0 + kSigmoid[k][0] * std::exp(-kSigmoid[k][1] * (a_deg - kSigmoid[k][0])));
}

double table_probability(double elevation_deg, size_t k) {
  const double a = std::clamp(elevation_deg, 0.0, 90.0);
  if (a >= kTable.back().alpha_deg) return kTable.back().p[k];
  if (a < kTable.front().alpha_deg) return kTable.front().p[k] * sigmoid(a, k) / sigmoid(kTable.front().alpha_deg, k);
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
  // A more crowded environment never has more LoS than a less crowded one.
  double p = 1.0;
  for (size_t k = 0; k + 1 <= static_cast<size_t>(env); ++k) p = std::min(p, table_probability(elevation_deg, k));
  return p;
}

}  // namespace uavloc::sim
