// uavloc-health: exits 0 when a uavloc service is alive and working according to its own
// ServiceHealth, 1 otherwise. For container health checks (`docker inspect` shows the result) and
// for scripts that wait for a service. Matches services by kind and, by default, by this host's
// name, so in a container it checks the container's own service.
#include <CLI/CLI.hpp>

#include "uavloc/runtime/cli_checks.hpp"
#include <spdlog/spdlog.h>
#include <unistd.h>

#include "uavloc/runtime/admission.hpp"
#include "uavloc/runtime/service.hpp"

namespace {

using namespace uavloc;

const char* state_name(uavloc_ServiceState s) {
  switch (s) {
    case uavloc_SERVICE_STARTING: return "starting";
    case uavloc_SERVICE_RUNNING: return "running";
    case uavloc_SERVICE_DEGRADED: return "degraded";
    case uavloc_SERVICE_STOPPING: return "stopping";
  }
  return "?";
}

}  // namespace

int main(int argc, char** argv) {
  ShutdownSignal shutdown;
  CLI::App app{
      "uavloc-health: checks a uavloc service through its ServiceHealth topic.\n"
      "Exit status 0 when a matching service is alive and RUNNING (or DEGRADED with --allow-degraded), 1 otherwise."};
  CommonOptions common;
  std::string kind;
  std::string host;
  bool any_host = false;
  bool allow_degraded = false;
  double timeout_s = 5;
  add_common_options(app, common);
  app.add_option("--kind", kind, "Service kind, e.g. localizer, gateway-uwb")->required();
  app.add_option("--host", host, "Host name in the service id (default: this host)");
  app.add_flag("--any-host", any_host, "Match the kind on any host");
  app.add_flag("--allow-degraded", allow_degraded, "Count DEGRADED (e.g. a gateway waiting for its device) as healthy");
  app.add_option("--timeout", timeout_s, "Seconds to wait for the service's health")
      ->check(uavloc::cli::positive())
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (host.empty()) {
    char h[256] = "";
    gethostname(h, sizeof h - 1);
    host = h;
  }
  setup_logging(common.log_level == "info" ? "warn" : common.log_level, "health");
  return run_main("health", [&] {
    const auto cfg = config::load(common.config_path);
    const dds::Participant p = open_participant("health", "health@" + host + ":" + std::to_string(getpid()), common, cfg);
    dds::Subscription<uavloc_ServiceHealth> sub(p);
    Health unused;
    WriterCheck check(sub.reader.handle(), "ServiceHealth", unused);
    const std::string prefix = kind + "@" + host + ":";
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    dds::WaitSet ws(p);
    dds::ReadCondition rc(sub.reader.handle());
    ws.attach(rc.handle(), 1);
    std::string seen;
    while (std::chrono::steady_clock::now() < deadline && !shutdown.requested()) {
      ws.wait(std::chrono::milliseconds(200));
      bool ok = false;
      sub.reader.take([&](const dds::Sample<uavloc_ServiceHealth>& s) {
        if (!s.info.valid_data || s.info.instance_state != DDS_IST_ALIVE) return;
        // Only a writer whose declared identity is that kind speaks for it.
        if (!check.allowed(s.info)) return;
        const auto who = check.identity(s.info.publication_handle);
        if (!who || who->kind != s.data.kind) return;
        const std::string id = s.data.service_id;
        if (std::string(s.data.kind) != kind || (!any_host && id.rfind(prefix, 0) != 0)) return;
        seen = id + " " + state_name(s.data.state);
        ok |= s.data.state == uavloc_SERVICE_RUNNING || (allow_degraded && s.data.state == uavloc_SERVICE_DEGRADED);
      });
      if (ok) {
        std::printf("healthy: %s\n", seen.c_str());
        return EXIT_SUCCESS;
      }
    }
    std::printf("unhealthy: %s\n", seen.empty() ? ("no ServiceHealth from " + kind + (any_host ? "" : " on " + host)).c_str()
                                                : seen.c_str());
    return EXIT_FAILURE;
  });
}
