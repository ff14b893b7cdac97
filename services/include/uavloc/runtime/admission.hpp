#pragma once
// What a uavloc reader admits (defence in depth under DDS Security, the only defence on the
// unsecured loopback demo):
//
// - WriterCheck: a sample is admitted only from a writer whose kind (its participant's declared
//   identity, copied into the writer's USER_DATA) the access table lets publish the topic. A
//   foreign writer is counted in ServiceHealth (foreign_<Topic>) and logged once.
// - The mission run: every run of a mission has a fresh 64-bit run id, chosen by the survey and
//   published in MissionState.run_id; every sample carries the run it belongs to. Consumers
//   (RunScope) work for one run (the first authorised MissionState of their mission, or
//   --run-id) and refuse samples of any other: a stale writer of an earlier run, or a second
//   mission on the same domain, cannot touch this one (other_run_<Topic>, logged once per run).
//   Publishers of sensor data (RunFollower, RunStampedWriter) stamp the run they follow; they
//   hold their first samples until a MissionState names the run (at most kRunHold, then they
//   publish with run 0, which only a run-0 consumer admits) and follow a new run once the
//   current one is DONE or its survey is gone.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>

#include "uavloc/runtime/access.hpp"
#include "uavloc/runtime/service.hpp"

namespace uavloc {

// --- run ids ----------------------------------------------------------------------------------
uint64_t new_run_id();                                      // random, never 0
std::string format_run_id(uint64_t run);                    // 16 hex digits
std::optional<uint64_t> parse_run_id(std::string_view s);   // 1..16 hex digits, not 0
// --run-id, else $UAVLOC_RUN_ID, else none. Throws std::invalid_argument for a malformed one.
std::optional<uint64_t> configured_run_id(const CommonOptions& common);

// --- who wrote a sample -----------------------------------------------------------------------
class WriterCheck {
 public:
  // reader: the DDS reader the samples come from; topic: its topic name (access table name).
  // Sets the reader's subscription-matched listener (the reader must have no other).
  WriterCheck(dds_entity_t reader, std::string topic, Health& health,
              const access::Table& table = access::Table::builtin());
  ~WriterCheck();
  WriterCheck(const WriterCheck&) = delete;
  WriterCheck& operator=(const WriterCheck&) = delete;
  // True when the sample's writer may publish the topic (call for valid samples, on one thread).
  bool allowed(const dds_sample_info_t& info);
  // The writer's declared identity (nullopt: none declared, or never resolved).
  std::optional<access::Identity> identity(dds_instance_handle_t publication);

 private:
  struct Writer {
    std::optional<access::Identity> id;
    std::string guid;  // for messages, when it declared no identity
  };
  void resolve(dds_entity_t reader, dds_instance_handle_t publication);  // any thread

  dds_entity_t reader_;
  std::string topic_;
  const access::Table& table_;
  std::atomic<uint64_t>& counter_;
  std::mutex mu_;
  std::map<dds_instance_handle_t, Writer> writers_;  // filled on match (Cyclone's listener thread)
  std::map<dds_instance_handle_t, bool> verdicts_;  // loop thread only: no lock per sample
};

// --- the run a consumer works for -------------------------------------------------------------
class RunScope {
 public:
  RunScope(Health& health, std::string mission_id, std::optional<uint64_t> fixed);
  bool known() const { return known_; }
  uint64_t id() const { return run_; }
  // An authorised MissionState: true when it is this run's (adopting its run when none is known
  // yet). Another mission's or another run's is counted and logged once.
  bool accept_mission(const uavloc_MissionState& m);
  // A sample of `topic` stamped with `run`, once known(): true when it is this run's.
  bool accept(uint64_t run, const char* topic);

 private:
  Health& health_;
  std::string mission_id_;
  bool known_ = false;
  uint64_t run_ = 0;
  std::set<uint64_t> warned_runs_;
  std::set<std::string> warned_missions_;
};

// Samples that arrived before the run was known, kept in order until it is (bounded: the oldest
// go first, counted as `dropped`).
template <class T>
class Backlog {
 public:
  explicit Backlog(size_t cap = 200000) : cap_(cap) {}
  void push(const T& s) {
    if (items_.size() >= cap_) {
      items_.pop_front();
      ++dropped_;
    }
    items_.push_back(s);
  }
  template <class F>
  void drain(F&& fn) {
    while (!items_.empty()) {
      fn(items_.front());
      items_.pop_front();
    }
  }
  size_t size() const { return items_.size(); }
  uint64_t dropped() const { return dropped_; }

 private:
  size_t cap_;
  std::deque<T> items_;
  uint64_t dropped_ = 0;
};

// --- the run a publisher stamps ---------------------------------------------------------------
inline constexpr std::chrono::seconds kRunHold{5};

class RunFollower {
 public:
  RunFollower(const dds::Participant& p, Health& health, std::string mission_id,
              std::optional<uint64_t> fixed);
  // The MissionState read condition: call poll() when it triggers (Service::on_readable).
  dds_entity_t condition() const { return rc_.handle(); }
  void poll();
  bool known() const { return known_.load(); }
  uint64_t current() const { return run_.load(); }

 private:
  bool writer_alive(dds_instance_handle_t h) const;

  Health& health_;
  std::string mission_id_;
  bool fixed_;
  dds::Subscription<uavloc_MissionState> sub_;
  dds::ReadCondition rc_;
  WriterCheck check_;
  std::atomic<bool> known_{false};
  std::atomic<uint64_t> run_{0};
  dds_instance_handle_t run_writer_ = 0;
  bool run_done_ = false;
};

// Logs (once per writer) that no MissionState named a run within `hold`.
void warn_no_run(const char* topic, std::chrono::nanoseconds hold);

// A writer whose samples carry the followed run (T has a uint64 run_id). Holds samples while no
// run is known, for at most `hold`, then publishes them with run 0. Thread-safe.
template <class T>
class RunStampedWriter {
 public:
  RunStampedWriter(const dds::Participant& p, const RunFollower& run, std::chrono::nanoseconds hold = kRunHold)
      : pub_(p), run_(run), hold_(hold), start_(std::chrono::steady_clock::now()) {}

  void write(const T& sample) {
    std::lock_guard lock(mu_);
    held_.push(sample);
    flush_locked();
  }
  // Publishes what is held once the run is known or the hold expired (call periodically too).
  void flush() {
    std::lock_guard lock(mu_);
    flush_locked();
  }
  size_t held() const {
    std::lock_guard lock(mu_);
    return held_.size();
  }
  const dds::Writer<T>& writer() const { return pub_.writer; }

 private:
  void flush_locked() {
    if (!run_.known() && std::chrono::steady_clock::now() - start_ < hold_) return;
    if (!run_.known() && !warned_) {
      warned_ = true;
      warn_no_run(dds::TopicTraits<T>::name(), hold_);
    }
    const uint64_t run = run_.current();
    held_.drain([&](T s) {
      s.run_id = run;
      pub_.writer.write(s);
    });
  }
  dds::Publication<T> pub_;
  const RunFollower& run_;
  std::chrono::nanoseconds hold_;
  std::chrono::steady_clock::time_point start_;
  mutable std::mutex mu_;
  Backlog<T> held_;
  bool warned_ = false;
};

}  // namespace uavloc
