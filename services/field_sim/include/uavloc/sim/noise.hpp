#pragma once
// The paper's error sources as random processes. Accuracies are the paper's "maximum absolute
// errors"; the processes are scaled so those bounds hold (UWB: always; GPS/baro: 95 % of the time).
#include <cmath>
#include <random>

namespace uavloc::sim {

using Rng = std::mt19937_64;

// Zero-mean Gaussian of sigma, truncated (by rejection) at +-bound. The UWB instrumental error:
// sigma = eps_s / 2, bound = eps_s.
class TruncatedGaussian {
 public:
  TruncatedGaussian(double sigma, double bound) : sigma_(sigma), bound_(bound) {}
  double draw(Rng& rng) const {
    if (sigma_ <= 0 || bound_ <= 0) return 0;
    std::normal_distribution<double> n(0, sigma_);
    for (;;) {
      const double v = n(rng);
      if (std::abs(v) <= bound_) return v;
    }
  }

 private:
  double sigma_, bound_;
};

// First-order Gauss-Markov process (stationary standard deviation sigma, correlation time tau):
// x' = a x + sqrt(1 - a^2) sigma w, a = exp(-dt / tau). Starts from a stationary draw.
class GaussMarkov {
 public:
  GaussMarkov(double sigma, double tau_s, Rng& rng) : sigma_(sigma), tau_s_(tau_s) {
    x_ = sigma_ > 0 ? std::normal_distribution<double>(0, sigma_)(rng) : 0;
  }
  double step(double dt_s, Rng& rng) {
    if (sigma_ <= 0) return x_ = 0;
    const double a = std::exp(-dt_s / tau_s_);
    x_ = a * x_ + std::sqrt(1 - a * a) * std::normal_distribution<double>(0, sigma_)(rng);
    return x_;
  }
  double value() const { return x_; }

 private:
  double sigma_, tau_s_, x_ = 0;
};

// Per-axis sigma of a 2-D isotropic Gaussian whose norm stays within r 95 % of the time
// (Rayleigh: P(|e| <= r) = 1 - exp(-r^2 / 2 sigma^2)).
inline double sigma_2d_95(double r) { return r / std::sqrt(-2.0 * std::log(0.05)); }
// Sigma of a 1-D Gaussian within +-r 95 % of the time.
inline double sigma_1d_95(double r) { return r / 1.959964; }

}  // namespace uavloc::sim
