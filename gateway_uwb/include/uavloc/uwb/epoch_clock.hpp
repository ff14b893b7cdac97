#pragma once
// Epoch clock recovery: PANS epochs are periodic (the tag's update rate, 10 Hz by default), but the
// station only learns of an epoch some time after it happened -- when its lec line arrives, or
// when a dwm_loc_get poll first returns it -- and those delays jitter (scheduling, the pty or UART,
// the poll phase). EpochClock turns the time bracket of each new epoch into a stamp on a recovered
// periodic grid t_k = phase + k * period.
//
// Input per new epoch: a bracket [earliest, latest] in which it happened. `latest` is a hard bound
// (delays are one-sided: nothing arrives before it happened); `earliest` bounds the delay from the
// other side (hard in TLV mode: the previous request did not see the epoch; an assumed maximum
// jitter for streamed lines).
//
// Model and fit: the grid is the lower envelope of the `latest` bounds, so it follows the
// least-delayed epochs. Period: over the last period_window_epochs slots, the least-delayed epoch
// of every block of 16 slots; the supporting line of the lower convex hull of those points at
// their mean slot (the line below every point that is closest to them in sum) gives the period,
// held at its last estimate (the nominal one at first) until they span min_period_span slots, and
// kept within max_rate_error of the nominal (a tag or simulator clock running slightly fast or
// slow is tracked, nothing else). Phase: the line of that period through the lowest `latest` of
// the last window_epochs slots.
// Index of a new epoch: the first slot after the previous epoch's that is not before `earliest`
// (a gap of several periods without data gives missing epochs, their number inferred from the
// bracket). The epoch is consistent when that slot also is not after `latest` by more than the
// allowed drop (a lower `latest` than the grid predicts lowers the envelope; locked: at most
// max_drop, acquiring: up to half a period).
// States:
//   acquiring --lock_epochs consecutive consistent epochs--> locked (stamps from the grid)
//   acquiring --an inconsistent epoch--> acquiring again from that epoch
//   locked --inconsistent: stamped with the fallback, kept out of the fit; relock_votes of the last
//       relock_window epochs inconsistent (a device reset, a jump)--> acquiring (relocks)
//   locked --the last rise_epochs epochs all later than the grid by more than rise (a jump later
//       than the grid, within the bracket)--> the fit restarts from those epochs, still locked
//       (relocks)
//   any --no epoch for max_gap--> acquiring (the index after a long silence is not trusted)
// While not locked, update() returns the caller's fallback stamp (the session's own stamping).
// Deterministic and pure: no I/O, no clock of its own. Not thread-safe.
#include <cstddef>
#include <cstdint>
#include <deque>

namespace uavloc::uwb {

struct EpochClockOptions {
  double epoch_hz = 10;            // nominal epoch rate (PANS update rate x simulator speed)
  double max_rate_error = 1e-3;    // tracked period within +-0.1 % of the nominal
  size_t window_epochs = 256;      // grid slots in the phase fit
  size_t period_window_epochs = 4096;  // grid slots in the period fit
  size_t min_period_span = 64;     // slots spanned before the period is estimated from the data
  size_t lock_epochs = 16;         // consecutive consistent epochs to lock
  size_t relock_window = 8;        // locked: of the last relock_window epochs ...
  size_t relock_votes = 4;         // ... this many inconsistent ones drop the lock
  size_t rise_epochs = 32;         // locked: this many epochs in a row ...
  double rise_fraction = 0.25;     // ... all later than the grid by this fraction of the period
  double max_drop_fraction = 0.125;  // locked: `latest` may undercut the grid by this much
  int64_t tolerance_ns = 500'000;  // slack on the bracket bounds (rounding, slow drift)
  int64_t max_gap_ns = 10'000'000'000;  // silence after which the grid is re-acquired
};

struct EpochStamp {
  int64_t stamp_ns = 0;
  bool locked = false;  // stamp_ns on the grid (else the fallback)
};

struct EpochClockStats {
  uint64_t epochs = 0;
  uint64_t locked_epochs = 0;  // stamped from the grid
  uint64_t inconsistent = 0;   // brackets without a grid slot (while locked or acquiring)
  uint64_t locks = 0;          // acquisitions that reached the lock
  uint64_t relocks = 0;        // locks dropped or fits restarted after a jump, a gap, a reset
  uint64_t abs_correction_us = 0;  // sum over locked epochs of |grid stamp - fallback|
};

class EpochClock {
 public:
  explicit EpochClock(EpochClockOptions opt = {});

  // A new epoch happened within [earliest_ns, latest_ns] (earliest > latest is read as latest).
  // fallback_ns: the stamp to use while not locked.
  EpochStamp update(int64_t earliest_ns, int64_t latest_ns, int64_t fallback_ns);
  // Forget the grid (a reconnect, a device reset): acquire again from the next epoch.
  void reset();

  bool locked() const { return locked_; }
  double period_ns() const { return period_; }
  double nominal_period_ns() const { return nominal_; }
  // Grid time of slot k relative to the current reference (for logs and tests).
  const EpochClockStats& stats() const { return stats_; }

 private:
  struct Sample {
    int64_t k;
    double earliest;  // relative to ref_ns_
    double latest;
  };
  struct Block {
    int64_t k;  // the least-delayed epoch of its block of kBlock slots
    double latest;
  };
  static constexpr size_t kBlock = 16;
  void start(int64_t earliest_ns, int64_t latest_ns);
  void fit();
  void add_block(int64_t k, double latest);
  void rebuild_blocks();
  double grid(int64_t k) const { return phase_ + period_ * static_cast<double>(k); }
  void drop_lock();
  void note_vote(bool inconsistent);

  EpochClockOptions opt_;
  double nominal_;
  double period_;
  double phase_ = 0;  // grid time of k = 0, relative to ref_ns_
  int64_t ref_ns_ = 0;
  std::deque<Sample> window_;
  std::deque<Block> blocks_;
  std::deque<bool> votes_;  // locked: the last relock_window epochs, true = inconsistent
  int64_t last_k_ = 0;
  int64_t last_latest_ns_ = 0;
  size_t consistent_run_ = 0;
  size_t rise_run_ = 0;
  bool started_ = false;
  bool locked_ = false;
  EpochClockStats stats_;
};

}  // namespace uavloc::uwb
