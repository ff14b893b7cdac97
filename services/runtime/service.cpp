#include "uavloc/runtime/service.hpp"

#include <CLI/CLI.hpp>

#include "uavloc/runtime/cli_checks.hpp"
#include <dlfcn.h>
#include <signal.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "uavloc/runtime/access.hpp"

namespace uavloc {

void add_common_options(CLI::App& app, CommonOptions& o) {
  app.add_option("--config", o.config_path,
                 "Station config, protobuf text format (default: the embedded paper testbed)")
      ->check(CLI::ExistingFile);
  app.add_option("--log-level", o.log_level, "Log level")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}))
      ->capture_default_str();
  app.add_option("--domain", o.domain, "DDS domain id (default: the config's dds.domain_id)")
      ->check(uavloc::cli::range(0, 232));
  app.add_option("--service-id", o.service_id,
                 "Id in ServiceHealth (default: <kind>@<host>:<pid>)");
  app.add_option("--run-id", o.run_id,
                 "Mission run id, 16 hex digits: the survey publishes it in MissionState (default: "
                 "$UAVLOC_RUN_ID, else a fresh one); the others admit (and stamp) only this run "
                 "(default: the run the mission's MissionState names)");
  app.add_option("--security", o.security_dir,
                 "DDS Security directory made by `deploy/uavloc certs`: authenticate with this "
                 "kind's identity, encrypted, only the access table's topics (default: "
                 "$UAVLOC_SECURITY_DIR, else the config's dds.security_dir, else unsecured)");
}

std::string security_dir(const CommonOptions& o, const config::StationConfig& cfg) {
  if (!o.security_dir.empty()) return o.security_dir;
  if (const char* env = std::getenv("UAVLOC_SECURITY_DIR"); env && *env) return env;
  return cfg.dds().security_dir();
}

const config::Drone& drone_or_first(const config::StationConfig& cfg, const std::string& id,
                                    const char* settings) {
  if (const config::Drone* d = config::find_drone(cfg, id)) return *d;
  if (!id.empty())
    spdlog::warn("drone '{}' is not in the config; using the {} of its first drone '{}'", id, settings,
                 cfg.drone(0).id());
  return cfg.drone(0);
}

namespace {

// Debian ships the DDS Security plugins in a subdirectory of libddsc's (libddsc0debian/); other
// builds beside it. Found from where libddsc was loaded, so no path is hard-coded.
std::string security_plugin(const std::string& name) {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&dds_create_participant), &info) && info.dli_fname) {
    const auto dir = std::filesystem::path(info.dli_fname).parent_path();
    for (const auto& cand : {dir / "libddsc0debian" / ("lib" + name + ".so"), dir / ("lib" + name + ".so")})
      if (std::filesystem::exists(cand)) return cand.string();
  }
  return name;  // let the loader search
}

}  // namespace

dds::Participant open_participant(const std::string& kind, const std::string& service_id,
                                  const CommonOptions& o, const config::StationConfig& cfg) {
  const dds_domainid_t domain = o.domain >= 0 ? static_cast<dds_domainid_t>(o.domain)
                                              : static_cast<dds_domainid_t>(cfg.dds().domain_id());
  return open_participant(kind, service_id, domain, security_dir(o, cfg));
}

dds::Participant open_participant(const std::string& kind, const std::string& service_id, dds_domainid_t domain,
                                  const std::string& dir) {
  dds::Qos q;
  const std::string ud = access::encode({kind, service_id});
  dds_qset_userdata(q.get(), ud.data(), ud.size());
  if (!dir.empty()) {
    namespace fs = std::filesystem;
    const fs::path root(dir), mine = fs::path(dir) / kind;
    const fs::path files[] = {root / "identity_ca.pem", root / "permissions_ca.pem", root / "governance.p7s",
                              mine / "identity.pem", mine / "identity_key.pem", mine / "permissions.p7s"};
    for (const auto& f : files)
      if (!fs::exists(f))
        throw std::runtime_error("DDS Security: " + f.string() + " missing (no identity for kind '" + kind +
                                 "' in " + dir + "? make it with `deploy/uavloc certs " + dir + "`)");
    auto uri = [](const fs::path& p) { return "file:" + fs::absolute(p).string(); };
    const std::pair<const char*, std::string> props[] = {
        {"dds.sec.auth.library.path", security_plugin("dds_security_auth")},
        {"dds.sec.auth.library.init", "init_authentication"},
        {"dds.sec.auth.library.finalize", "finalize_authentication"},
        {"dds.sec.crypto.library.path", security_plugin("dds_security_crypto")},
        {"dds.sec.crypto.library.init", "init_crypto"},
        {"dds.sec.crypto.library.finalize", "finalize_crypto"},
        {"dds.sec.access.library.path", security_plugin("dds_security_ac")},
        {"dds.sec.access.library.init", "init_access_control"},
        {"dds.sec.access.library.finalize", "finalize_access_control"},
        {"dds.sec.auth.identity_ca", uri(files[0])},
        {"dds.sec.access.permissions_ca", uri(files[1])},
        {"dds.sec.access.governance", uri(files[2])},
        {"dds.sec.auth.identity_certificate", uri(files[3])},
        {"dds.sec.auth.private_key", uri(files[4])},
        {"dds.sec.access.permissions", uri(files[5])},
    };
    for (const auto& [k, v] : props) dds_qset_prop(q.get(), k, v.c_str());
  }
  try {
    return dds::Participant(domain, q);
  } catch (const dds::DdsError& e) {
    if (dir.empty()) throw;
    throw std::runtime_error(std::string(e.what()) + " with DDS Security from " + dir +
                             " (certificate expired or not from this station's CA? see docs/security.md)");
  }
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
    if (storage.size() == kMaxHealthCounters) break;  // the IDL bound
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
      participant_(open_participant(kind_, id_, common, cfg)),
      health_pub_(participant_),
      guard_(participant_),
      waitset_(participant_) {
  waitset_.attach(guard_.handle(), 0);
  shutdown_token_ = shutdown_.on_shutdown([this] { guard_.trigger(); });
  const std::string sec = security_dir(common, cfg);
  spdlog::info("{} on DDS domain {} (CYCLONEDDS_URI={}), {}", id_, domain_of(common, cfg),
               std::getenv("CYCLONEDDS_URI") ? std::getenv("CYCLONEDDS_URI") : "<unset>",
               sec.empty() ? std::string("unsecured") : "DDS Security from " + sec);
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
  // DDS's own statuses: counters in every service's health, and a warning when one grows (at most
  // one per kind every 10 s; the counter carries the rest).
  const dds::StatusTotals st = dds::status_totals(participant_.handle());
  health_.counter("dds_sample_lost") = st.sample_lost;
  health_.counter("dds_sample_rejected") = st.sample_rejected;
  health_.counter("dds_incompatible_qos") = st.incompatible_qos;
  const auto now = std::chrono::steady_clock::now();
  auto report = [&](size_t k, uint64_t total, uint64_t before, const std::string& topic, const char* what) {
    if (total <= before || now - dds_status_logged_[k] < std::chrono::seconds(10)) return false;
    spdlog::warn("DDS: {} on {} ({} in all; counter dds_{})", what, topic.empty() ? "a topic" : topic, total,
                 k == 0 ? "sample_lost" : k == 1 ? "sample_rejected" : "incompatible_qos");
    dds_status_logged_[k] = now;
    return true;
  };
  dds::StatusTotals logged = dds_status_;
  if (report(0, st.sample_lost, dds_status_.sample_lost, st.sample_lost_topic, "samples lost before a reader got them"))
    logged.sample_lost = st.sample_lost;
  if (report(1, st.sample_rejected, dds_status_.sample_rejected, st.sample_rejected_topic,
             "samples rejected by a reader's resource limits"))
    logged.sample_rejected = st.sample_rejected;
  if (report(2, st.incompatible_qos, dds_status_.incompatible_qos, st.incompatible_qos_topic,
             "a match refused for incompatible QoS"))
    logged.incompatible_qos = st.incompatible_qos;
  dds_status_ = logged;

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
