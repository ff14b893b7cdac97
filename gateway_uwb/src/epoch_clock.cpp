#include "uavloc/uwb/epoch_clock.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace uavloc::uwb {

EpochClock::EpochClock(EpochClockOptions opt)
    : opt_(opt), nominal_(opt.epoch_hz > 0 ? 1e9 / opt.epoch_hz : 0), period_(nominal_) {
  if (!(opt_.epoch_hz > 0)) throw std::invalid_argument("EpochClock: epoch_hz must be > 0");
  if (opt_.window_epochs < 2 || opt_.lock_epochs < 1 || opt_.relock_window < 1 || opt_.rise_epochs < 1) {
    throw std::invalid_argument("EpochClock: window_epochs >= 2, lock/relock/rise counts >= 1");
  }
}

void EpochClock::reset() {
  if (locked_) drop_lock();
  started_ = false;
  window_.clear();
  votes_.clear();
}

void EpochClock::drop_lock() {
  locked_ = false;
  ++stats_.relocks;
}

void EpochClock::start(int64_t earliest_ns, int64_t latest_ns) {
  started_ = true;
  ref_ns_ = latest_ns;
  window_.clear();
  votes_.clear();
  window_.push_back({0, static_cast<double>(earliest_ns - latest_ns), 0.0});
  rebuild_blocks();
  last_k_ = 0;
  last_latest_ns_ = latest_ns;
  consistent_run_ = 1;
  rise_run_ = 0;
  fit();
}

void EpochClock::note_vote(bool inconsistent) {
  votes_.push_back(inconsistent);
  while (votes_.size() > opt_.relock_window) votes_.pop_front();
}

// The period: the supporting line of the lower convex hull of the block minima (k, latest) at
// their mean k, over up to period_window_epochs slots. The phase: the lowest `latest` of the
// recent window under that period. Computed on residuals from the current line so that the
// numbers stay small (ms, not hours of ns).
void EpochClock::fit() {
  const double p0 = period_;
  const int64_t k0 = blocks_.front().k;
  const auto span = static_cast<size_t>(blocks_.back().k - k0);
  if (span >= opt_.min_period_span && blocks_.size() >= 2) {
    struct P {
      double k, y;
    };
    std::vector<P> hull;
    double k_sum = 0;
    for (const auto& b : blocks_) {
      const P p{static_cast<double>(b.k - k0), b.latest - p0 * static_cast<double>(b.k)};
      k_sum += p.k;
      while (hull.size() >= 2) {
        const P& o = hull[hull.size() - 2];
        const P& a = hull.back();
        if ((a.k - o.k) * (p.y - o.y) - (a.y - o.y) * (p.k - o.k) > 0) break;
        hull.pop_back();
      }
      hull.push_back(p);
    }
    const double k_mean = k_sum / static_cast<double>(blocks_.size());
    size_t i = 0;
    while (i + 2 < hull.size() && hull[i + 1].k < k_mean) ++i;
    const double slope = (hull[i + 1].y - hull[i].y) / (hull[i + 1].k - hull[i].k);
    const double lo = nominal_ * (1 - opt_.max_rate_error), hi = nominal_ * (1 + opt_.max_rate_error);
    period_ = std::clamp(p0 + slope, lo, hi);
  }
  double c = INFINITY;
  for (const auto& s : window_) c = std::min(c, s.latest - period_ * static_cast<double>(s.k));
  phase_ = c;
}

void EpochClock::add_block(int64_t k, double latest) {
  const int64_t b = k / static_cast<int64_t>(kBlock);
  const double y = latest - nominal_ * static_cast<double>(k);
  if (!blocks_.empty() && blocks_.back().k / static_cast<int64_t>(kBlock) == b) {
    Block& last = blocks_.back();
    if (y < last.latest - nominal_ * static_cast<double>(last.k)) last = {k, latest};
  } else {
    blocks_.push_back({k, latest});
  }
  while (blocks_.front().k <= k - static_cast<int64_t>(opt_.period_window_epochs)) blocks_.pop_front();
}

void EpochClock::rebuild_blocks() {
  blocks_.clear();
  for (const auto& s : window_) add_block(s.k, s.latest);
}

EpochStamp EpochClock::update(int64_t earliest_ns, int64_t latest_ns, int64_t fallback_ns) {
  ++stats_.epochs;
  earliest_ns = std::min(earliest_ns, latest_ns);
  const double period_now = period_;
  if (!started_ || latest_ns - last_latest_ns_ > opt_.max_gap_ns ||
      latest_ns + static_cast<int64_t>(period_now) < last_latest_ns_) {
    // First epoch, a long silence or the station clock stepped back: acquire from here.
    if (locked_) drop_lock();
    start(earliest_ns, latest_ns);
    return {fallback_ns, false};
  }
  const double lo = static_cast<double>(earliest_ns - ref_ns_);
  const double hi = static_cast<double>(latest_ns - ref_ns_);
  const auto tol = static_cast<double>(opt_.tolerance_ns);
  // The first slot after the previous epoch's that is not before `earliest`.
  const auto k_lo = static_cast<int64_t>(std::ceil((lo - tol - phase_) / period_));
  const int64_t k = std::max(last_k_ + 1, k_lo);
  const double max_drop = (locked_ ? opt_.max_drop_fraction : 0.5) * period_;
  const bool consistent = grid(k) <= hi + tol + max_drop;
  last_latest_ns_ = std::max(last_latest_ns_, latest_ns);

  const auto inconsistent = [&]() -> EpochStamp {
    ++stats_.inconsistent;
    if (!locked_) {
      start(earliest_ns, latest_ns);  // the hypothesis was wrong: acquire from this epoch
      return {fallback_ns, false};
    }
    note_vote(true);
    if (static_cast<size_t>(std::count(votes_.begin(), votes_.end(), true)) >= opt_.relock_votes) {
      drop_lock();
      start(earliest_ns, latest_ns);
    }
    return {fallback_ns, false};
  };
  if (!consistent) return inconsistent();

  // Accepted when the refit (the envelope may have come down) still leaves every epoch of the
  // window at or after its `earliest`: a steady drop (a period beyond the tracked rate error) or
  // a jump earlier than the drop allowance breaks the older brackets.
  const double phase_before = phase_, period_before = period_;
  window_.push_back({k, lo, hi});
  const auto blocks_before = blocks_;
  add_block(k, hi);
  fit();
  const auto broken = [&](const Sample& s) { return grid(s.k) < s.earliest - tol; };
  if (std::any_of(window_.begin(), window_.end(), broken)) {
    if (!locked_ || broken(window_.back())) {
      window_.pop_back();
      blocks_ = blocks_before;
      phase_ = phase_before;
      period_ = period_before;
      return inconsistent();
    }
    // Locked: the envelope came down (by at most max_drop); the older epochs whose brackets it
    // leaves were late beyond their `earliest` (streamed lines) or predate a jump earlier.
    std::erase_if(window_, broken);
    rebuild_blocks();
    fit();
  }
  while (window_.front().k <= k - static_cast<int64_t>(opt_.window_epochs)) window_.pop_front();
  last_k_ = k;
  if (locked_) {
    note_vote(false);
    rise_run_ = hi - grid(k) > opt_.rise_fraction * period_ ? rise_run_ + 1 : 0;
    if (rise_run_ >= opt_.rise_epochs) {
      // Every recent epoch later than the grid by a good part of a period: the epochs moved
      // (within the bracket, so not inconsistent). Refit on the recent ones only.
      while (window_.size() > opt_.rise_epochs) window_.pop_front();
      rebuild_blocks();
      fit();
      rise_run_ = 0;
      ++stats_.relocks;
    }
  } else if (++consistent_run_ >= opt_.lock_epochs) {
    locked_ = true;
    ++stats_.locks;
    votes_.clear();
  }
  if (!locked_) return {fallback_ns, false};
  const int64_t stamp = ref_ns_ + std::llround(grid(k));
  ++stats_.locked_epochs;
  stats_.abs_correction_us += static_cast<uint64_t>(std::llabs(stamp - fallback_ns) / 1000);
  return {stamp, true};
}

}  // namespace uavloc::uwb
