#include "uavloc/localization/algorithm.hpp"

#include <array>

#include "uavloc/localization/lsq.hpp"
#include "uavloc/localization/paper.hpp"
#include "uavloc/localization/robust.hpp"

namespace uavloc::localization {
namespace {

// The registry: add an algorithm here (name, one-line summary, function) and it becomes
// selectable with --algorithms and is published under its name.
constexpr std::array kAlgorithms{
    AlgorithmInfo{"scan", "paper: one trilateration, two waypoints at d on one scan + one on another", &scan},
    AlgorithmInfo{"omni", "paper: coarse trilateration, then the triple with the best angles around it", &omni},
    AlgorithmInfo{"drbc", "paper: two circles (d1, d2) on one scan intersected, a third waypoint picks", &drbc},
    AlgorithmInfo{"drf", "paper: three waypoints at d, two chords, perpendicular bisectors meet", &drf},
    AlgorithmInfo{"ioc", "paper: intersection of four circles of radius d (A0..A3 on one scan)", &ioc},
    AlgorithmInfo{"ioa", "paper: intersection of two annuli (d - Iw, d) around A1, A2", &ioa},
    AlgorithmInfo{"robust", "weighted robust (Huber) Gauss-Newton on every slant, with covariance and CRB", &robust},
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
