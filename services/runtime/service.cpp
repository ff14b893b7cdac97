#include "uavloc/runtime/service.hpp"

#include <CLI/CLI.hpp>
#include <signal.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdlib>

namespace uavloc {

void add_common_options(CLI::App& app, CommonOptions& o) {
  app.add_option("--config", o.config_path,
                 "Station config, protobuf text format (default: the embedded paper testbed)")
      ->check(CLI::ExistingFile);
  app.add_option("--log-level", o.log_level, "Log level")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}))
      ->capture_default_str();
  app.add_option("--domain", o.domain, "DDS domain id (default: the config's dds.domain_id)")
      ->check(CLI::Range(0, 232));
  app.add_option("--service-id", o.service_id,
                 "Id in ServiceHealth (default: <kind>@<host>:<pid>)");
}

void setup_logging(const std::string& level, const std::string& kind) {
  auto logger = spdlog::stderr_color_mt(kind);
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ [%n] %v");
  spdlog::set_level(spdlog::level::from_str(level));
}

int run_main(const std::string& kind, const std::function<int()>& body) {
  try {
    return body();
  } catch (const std::exception& e) {
    if (auto l = spdlog::get(kind)) {
      l->critical("{}", e.what());
    } else {
      std::fprintf(stderr, "%s: %s\n", kind.c_str(), e.what());
    }
    return EXIT_FAILURE;
  }
}

// --- ShutdownSignal ---------------------------------------------------------------------------

ShutdownSignal::ShutdownSignal() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  // Blocked here, inherited by every thread created later (Cyclone's included), so only the
  // sigwait thread ever sees these signals.
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  thread_ = std::thread([this, set] {
    int sig = 0;
    while (sigwait(&set, &sig) == 0) {
      if (exiting_) return;  // our own wake-up from the destructor
      if (requested_) {
        // A second Ctrl-C while a clean stop is under way: the user wants out now.
        std::fprintf(stderr, "second signal, exiting immediately\n");
        std::_Exit(128 + sig);
      }
      spdlog::info("{} received, shutting down", sig == SIGINT ? "SIGINT" : "SIGTERM");
      request();
    }
  });
}

ShutdownSignal::~ShutdownSignal() {
  request();
  exiting_ = true;
  // sigwait only returns for signals in its set; a SIGINT aimed at that thread ends it without
  // killing the process because the signal stays blocked.
  pthread_kill(thread_.native_handle(), SIGINT);
  thread_.join();
}

void ShutdownSignal::request() {
  // The wake-ups run under the lock so remove() cannot return while one of them is running.
  std::lock_guard lock(mu_);
  if (requested_.exchange(true)) return;
  cv_.notify_all();
  for (auto& [token, f] : wakeups_) f();
}

int ShutdownSignal::on_shutdown(std::function<void()> fn) {
  std::lock_guard lock(mu_);
  if (requested_) {
    fn();
    return -1;
  }
  wakeups_.emplace(next_token_, std::move(fn));
  return next_token_++;
}

void ShutdownSignal::remove(int token) {
  std::lock_guard lock(mu_);
  wakeups_.erase(token);
}

bool ShutdownSignal::wait_for(std::chrono::nanoseconds timeout) {
  std::unique_lock lock(mu_);
  cv_.wait_for(lock, timeout, [this] { return requested_.load(); });
  return requested_;
}

// --- Health -----------------------------------------------------------------------------------

std::atomic<uint64_t>& Health::counter(const std::string& name) {
  std::lock_guard lock(mu_);
  auto& slot = counters_[name];
  if (!slot) slot = std::make_unique<std::atomic<uint64_t>>(0);
  return *slot;
}

void Health::set_state(uavloc_ServiceState s) {
  std::lock_guard lock(mu_);
  state_ = s;
}

uavloc_ServiceState Health::state() const {
  std::lock_guard lock(mu_);
  return state_;
}

void Health::error(const std::string& message) {
  std::lock_guard lock(mu_);
  last_error_ = message;
}

std::map<std::string, uint64_t> Health::snapshot() const {
  std::lock_guard lock(mu_);
  std::map<std::string, uint64_t> out;
  for (const auto& [k, v] : counters_) out[k] = v->load();
  return out;
}

void Health::fill(uavloc_ServiceHealth& out, std::vector<uavloc_Counter>& storage) const {
  std::lock_guard lock(mu_);
  storage.clear();
  for (const auto& [k, v] : counters_) {
    if (storage.size() == 32) break;  // the IDL bound
    uavloc_Counter c{};
    dds::copy_str(c.name, k);
    c.value = v->load();
    storage.push_back(c);
  }
  out.state = state_;
  dds::copy_str(out.last_error, last_error_);
  out.counters._buffer = storage.data();
  out.counters._length = out.counters._maximum = static_cast<uint32_t>(storage.size());
  out.counters._release = false;  // we own the buffer, DDS must not free it
}

// --- Service ----------------------------------------------------------------------------------

namespace {

std::string default_id(const std::string& kind) {
  char host[256] = "host";
  gethostname(host, sizeof host - 1);
  return kind + "@" + host + ":" + std::to_string(getpid());
}

dds_domainid_t domain_of(const CommonOptions& o, const config::StationConfig& c) {
  return o.domain >= 0 ? static_cast<dds_domainid_t>(o.domain)
                       : static_cast<dds_domainid_t>(c.dds().domain_id());
}

}  // namespace

Service::Service(std::string kind, const CommonOptions& common, const config::StationConfig& cfg,
                 ShutdownSignal& shutdown)
    : kind_(std::move(kind)),
      id_(common.service_id.empty() ? default_id(kind_) : common.service_id),
      cfg_(cfg),
      shutdown_(shutdown),
      participant_(domain_of(common, cfg)),
      health_pub_(participant_),
      guard_(participant_),
      waitset_(participant_) {
  waitset_.attach(guard_.handle(), 0);
  shutdown_token_ = shutdown_.on_shutdown([this] { guard_.trigger(); });
  spdlog::info("{} on DDS domain {} (CYCLONEDDS_URI={})", id_, domain_of(common, cfg),
               std::getenv("CYCLONEDDS_URI") ? std::getenv("CYCLONEDDS_URI") : "<unset>");
}

Service::~Service() {
  shutdown_.remove(shutdown_token_);
  // Tell readers we are going away before the participant disappears.
  health_.set_state(uavloc_SERVICE_STOPPING);
  try {
    publish_health();
  } catch (...) {
  }
}

void Service::on_readable(dds_entity_t condition, std::function<void()> fn) {
  handlers_.push_back(std::move(fn));
  waitset_.attach(condition, static_cast<dds_attach_t>(handlers_.size()));
}

void Service::every(std::chrono::milliseconds period, std::function<void()> fn) {
  periodic_.push_back({period, std::chrono::steady_clock::now() + period, std::move(fn)});
}

void Service::stop() { shutdown_.request(); }

void Service::publish_health() {
  uavloc_ServiceHealth h{};
  std::vector<uavloc_Counter> storage;
  dds::copy_str(h.service_id, id_);
  dds::copy_str(h.kind, kind_);
  h.stamp_ns = SystemClock::instance().now_ns();
  h.pid = static_cast<int32_t>(getpid());
  health_.fill(h, storage);
  health_pub_.writer.write(h);
}

int Service::run() {
  using clock = std::chrono::steady_clock;
  if (health_.state() == uavloc_SERVICE_STARTING) health_.set_state(uavloc_SERVICE_RUNNING);
  publish_health();
  auto next_health = clock::now() + std::chrono::seconds(1);
  while (!shutdown_.requested()) {
    auto wake_at = next_health;
    for (const auto& p : periodic_) wake_at = std::min(wake_at, p.next);
    const auto timeout = std::max(clock::duration::zero(), wake_at - clock::now());
    for (dds_attach_t a : waitset_.wait(timeout)) {
      if (a == 0) {
        guard_.reset();
      } else {
        handlers_[static_cast<size_t>(a - 1)]();
      }
    }
    const auto now = clock::now();
    for (auto& p : periodic_) {
      if (now >= p.next) {
        p.fn();
        p.next = std::max(p.next + p.period, now);
      }
    }
    if (now >= next_health) {
      publish_health();
      next_health = now + std::chrono::seconds(1);
    }
  }
  health_.set_state(uavloc_SERVICE_STOPPING);
  publish_health();
  return EXIT_SUCCESS;
}

}  // namespace uavloc
