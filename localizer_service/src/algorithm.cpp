#include "uavloc/localization/algorithm.hpp"

#include <array>

#include "uavloc/localization/lsq.hpp"

namespace uavloc::localization {
namespace {

// The registry: add an algorithm here (name, one-line summary, function) and it becomes
// selectable with --algorithm and is published under its name.
constexpr std::array kAlgorithms{
    AlgorithmInfo{"lsq", "least squares on every measurement (linear start, Gauss-Newton)", &lsq},
};

}  // namespace

std::span<const AlgorithmInfo> algorithms() { return kAlgorithms; }

const AlgorithmInfo* find_algorithm(std::string_view name) {
  for (const AlgorithmInfo& a : kAlgorithms)
    if (a.name == name) return &a;
  return nullptr;
}

}  // namespace uavloc::localization
