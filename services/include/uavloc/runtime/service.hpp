#pragma once
// The service runtime every uavloc executable shares (STYLE 6-8):
//
//   int main(int argc, char** argv) {
//     uavloc::ShutdownSignal shutdown;          // first: blocks SIGINT/SIGTERM in every thread
//     CLI::App app{"..."}; uavloc::CommonOptions common; uavloc::add_common_options(app, common);
//     ... CLI11_PARSE ...
//     return uavloc::run_main("kind", [&] { ...; Service svc("kind", common, cfg, shutdown); ...; return svc.run(); });
//   }
//
// ShutdownSignal: a sigwait thread turns SIGINT/SIGTERM into a flag and calls the registered
// wake-ups (each Service triggers a guard condition attached to its waitset), so blocked waits end
// at once and `docker stop` gets a clean exit.
// Service: participant, ServiceHealth publishing (1 Hz and on change), a waitset loop that
// dispatches read conditions and periodic tasks on the calling thread. Handlers run on that thread
// only; other threads talk to the loop through thread-safe Health counters or wake().
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "uavloc/runtime/clock.hpp"
#include "uavloc/runtime/config.hpp"
#include "uavloc/runtime/topics.hpp"

namespace CLI {
class App;
}

namespace uavloc {

struct CommonOptions {
  std::string config_path;  // empty: the embedded paper testbed
  std::string log_level = "info";
  int domain = -1;          // -1: from the config (dds.domain_id)
  std::string service_id;   // empty: "<kind>@<hostname>:<pid>"
  std::string run_id;       // empty: $UAVLOC_RUN_ID, else chosen by the survey / followed (admission.hpp)
  std::string security_dir; // empty: $UAVLOC_SECURITY_DIR, else the config's dds.security_dir, else unsecured
};

// Adds --config, --log-level, --domain, --service-id, --run-id, --security.
void add_common_options(CLI::App& app, CommonOptions& o);

// The DDS Security directory in effect (--security, $UAVLOC_SECURITY_DIR, dds.security_dir), or
// empty for an unsecured participant.
std::string security_dir(const CommonOptions& o, const config::StationConfig& cfg);

// A participant that declares who it is (USER_DATA "uavloc kind=K id=I", repeated by its writers)
// and, when a security directory is in effect, authenticates with the kind's identity from it
// (layout: deploy/uavloc certs). Throws with a clear message when the kind has no identity there.
dds::Participant open_participant(const std::string& kind, const std::string& service_id,
                                  const CommonOptions& o, const config::StationConfig& cfg);
dds::Participant open_participant(const std::string& kind, const std::string& service_id, dds_domainid_t domain,
                                  const std::string& security_dir = "");

// The config drone a gateway serves: the one with id `id` (--drone), or, for an empty id or one the
// config lacks, the first (a missing id is logged once, naming what is taken from the first).
const config::Drone& drone_or_first(const config::StationConfig& cfg, const std::string& id,
                                    const char* settings);

// Sets up spdlog (stderr, level by name: trace debug info warn error critical off).
void setup_logging(const std::string& level, const std::string& kind);

// Runs body, logs any exception, returns its exit status or EXIT_FAILURE.
int run_main(const std::string& kind, const std::function<int()>& body);

class ShutdownSignal {
 public:
  ShutdownSignal();  // must run before any other thread is created
  ~ShutdownSignal();
  ShutdownSignal(const ShutdownSignal&) = delete;
  ShutdownSignal& operator=(const ShutdownSignal&) = delete;

  bool requested() const { return requested_.load(); }
  void request();  // as if a signal arrived (also used by services that finish on their own)
  // Called (from the signal thread) once shutdown is requested; immediately if it already was.
  // Returns a token for remove(): whoever registers must remove before it goes away.
  int on_shutdown(std::function<void()> fn);
  void remove(int token);
  // Sleeps until shutdown or the timeout; returns requested().
  bool wait_for(std::chrono::nanoseconds timeout);

 private:
  std::atomic<bool> requested_{false};
  std::atomic<bool> exiting_{false};
  std::mutex mu_;
  std::condition_variable cv_;
  std::map<int, std::function<void()>> wakeups_;
  int next_token_ = 0;
  std::thread thread_;
};

// Thread-safe named counters and state, published as ServiceHealth.
class Health {
 public:
  // Stable reference, valid for the Health's lifetime; increment from any thread.
  std::atomic<uint64_t>& counter(const std::string& name);
  void set_state(uavloc_ServiceState s);
  void error(const std::string& message);  // records last_error (also logs nothing by itself)
  uavloc_ServiceState state() const;
  // Fills a sample (counters in name order); the sample's sequence points into `storage`.
  void fill(uavloc_ServiceHealth& out, std::vector<uavloc_Counter>& storage) const;
  std::map<std::string, uint64_t> snapshot() const;

 private:
  mutable std::mutex mu_;
  std::map<std::string, std::unique_ptr<std::atomic<uint64_t>>> counters_;
  uavloc_ServiceState state_ = uavloc_SERVICE_STARTING;
  std::string last_error_;
};

class Service {
 public:
  Service(std::string kind, const CommonOptions& common, const config::StationConfig& cfg,
          ShutdownSignal& shutdown);
  ~Service();

  const dds::Participant& participant() const { return participant_; }
  Health& health() { return health_; }
  const std::string& id() const { return id_; }
  const config::StationConfig& config() const { return cfg_; }

  // fn runs on the loop thread whenever `condition` (a read condition) triggers.
  void on_readable(dds_entity_t condition, std::function<void()> fn);
  // fn runs on the loop thread about every `period`.
  void every(std::chrono::milliseconds period, std::function<void()> fn);

  // Wakes the loop from another thread (e.g. after an I/O thread queued work).
  void wake() { guard_.trigger(); }
  void stop();
  bool stopping() const { return shutdown_.requested(); }

  // Publishes RUNNING, runs until stop()/signal, publishes STOPPING; returns EXIT_SUCCESS.
  int run();
  void publish_health();

 private:
  struct Periodic {
    std::chrono::milliseconds period;
    std::chrono::steady_clock::time_point next;
    std::function<void()> fn;
  };

  std::string kind_;
  std::string id_;
  config::StationConfig cfg_;
  ShutdownSignal& shutdown_;
  dds::Participant participant_;  // declared first among DDS members: destroyed last
  dds::Publication<uavloc_ServiceHealth> health_pub_;
  dds::GuardCondition guard_;
  dds::WaitSet waitset_;
  int shutdown_token_ = -1;
  Health health_;
  // DDS's own statuses (dds::status_totals) as last published, and when each kind was last logged.
  dds::StatusTotals dds_status_;
  std::array<std::chrono::steady_clock::time_point, 3> dds_status_logged_{};
  std::vector<std::function<void()>> handlers_;
  std::deque<Periodic> periodic_;
};

}  // namespace uavloc
