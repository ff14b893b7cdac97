#pragma once
// The UWB air-to-ground link of the paper's section "A2G links and ground error": whether a range
// is measured at all and how it is biased. Pure; randomness from the caller's Rng.
//
// P(LoS) by elevation and environment: the paper's table, the simulator's own copy (a2g.hpp; the
// localizer's `robust` expects NLoS with its own copy of the same model).
//
// A range (RangeModel::measure): dropped with dropout_probability; otherwise LoS with P(LoS).
// LoS ranges exist up to los_range_m (60), NLoS ones up to nlos_range_m (35) (judged on the true
// slant). An NLoS range is the true slant plus a positive bias drawn from an exponential of mean
// nlos_bias_m (the excess path of a diffracted or through-obstacle signal is never negative), plus
// the instrumental error. Systematic errors (issue 12's mismatch suite, both 0 by default): the
// range-proportional scale error (measured = true * (1 + range_scale) + ...: a clock-frequency or
// speed-of-light calibration error) and the caller's constant per-anchor offset (the module's
// antenna-delay calibration error, Flight draws one per GD); neither draws a random number here.
#include <optional>

#include "uavloc/sim/a2g.hpp"
#include "uavloc/sim/noise.hpp"

namespace uavloc::sim {

struct RangeModelParams {
  Environment environment = Environment::kSuburban;
  double los_range_m = 60;
  double nlos_range_m = 35;
  double nlos_bias_m = 0.3;
  double dropout_probability = 0;
  double eps_s_m = 0.10;     // instrumental accuracy; 0: exact
  bool white = false;        // instrumental error a plain Gaussian of sigma eps_s / 2 (no truncation)
  double range_scale = 0;    // measured slant = true slant * (1 + range_scale) + the other errors
  double anchor_bias_m = 0;  // Flight: each GD's constant offset ~ uniform [-anchor_bias_m, +anchor_bias_m]
};

struct RangeDraw {
  double slant_m;  // measured
  bool los;
  double bias_m;   // NLoS bias included in slant_m (0 in LoS)
  double instrumental_m;
  double systematic_m;  // true slant * range_scale + the anchor offset, included in slant_m
};

enum class RangeLoss { kNone, kDropout, kOutOfRange };

class RangeModel {
 public:
  explicit RangeModel(const RangeModelParams& p) : p_(p), uwb_(p.eps_s_m / 2, p.eps_s_m) {}
  // True slant and elevation; the draws happen in a fixed order (dropout, LoS, bias, error) so
  // the sequence of random numbers depends only on the calls. nullopt when no range is produced;
  // `why` (if given) says which. anchor_offset_m: the ranged anchor's constant offset (no draw).
  std::optional<RangeDraw> measure(double true_slant_m, double elevation_deg, Rng& rng,
                                   RangeLoss* why = nullptr, double anchor_offset_m = 0) const;
  const RangeModelParams& params() const { return p_; }

 private:
  RangeModelParams p_;
  TruncatedGaussian uwb_;
};

}  // namespace uavloc::sim
