#include "uavloc/sim/link_model.hpp"

#include <random>

namespace uavloc::sim {
std::optional<RangeDraw> RangeModel::measure(double true_slant_m, double elevation_deg, Rng& rng,
                                             RangeLoss* why, double anchor_offset_m) const {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double u_drop = u(rng), u_los = u(rng);  // always both: a fixed number of draws per call
  auto lost = [&](RangeLoss r) {
    if (why) *why = r;
    return std::nullopt;
  };
  if (u_drop < p_.dropout_probability) return lost(RangeLoss::kDropout);
  RangeDraw d{};
  d.los = u_los < los_probability(elevation_deg, p_.environment);
  if (true_slant_m > (d.los ? p_.los_range_m : p_.nlos_range_m)) return lost(RangeLoss::kOutOfRange);
  if (!d.los && p_.nlos_bias_m > 0) d.bias_m = std::exponential_distribution<double>(1.0 / p_.nlos_bias_m)(rng);
  if (p_.eps_s_m > 0) {
    d.instrumental_m = p_.white ? std::normal_distribution<double>(0, p_.eps_s_m / 2)(rng) : uwb_.draw(rng);
  }
  // range_scale and the offset are 0 by default: then true * 1 + 0 == true exactly and slant_m is
  // bit for bit what it was before they existed.
  d.systematic_m = true_slant_m * p_.range_scale + anchor_offset_m;
  d.slant_m = std::max(0.0, true_slant_m * (1 + p_.range_scale) + anchor_offset_m + d.bias_m + d.instrumental_m);
  if (why) *why = RangeLoss::kNone;
  return d;
}

}  // namespace uavloc::sim
