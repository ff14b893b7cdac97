// uavloc-test-pose-dump: prints every DronePose sample on a DDS domain as one JSON object per line
// (stdout, flushed), for tests written in Python. Runs until SIGINT/SIGTERM or --duration-s.
// The first line is {"event":"ready"} once the reader exists (DronePose is transient-local, so
// samples published before that are delivered too, up to the topic's history depth).
#include <CLI/CLI.hpp>

#include "uavloc/runtime/cli_checks.hpp"
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "uavloc/runtime/service.hpp"
#include "uavloc/runtime/topics.hpp"

namespace {

const char* link_name(uavloc_LinkState l) {
  switch (l) {
    case uavloc_LINK_OK: return "OK";
    case uavloc_LINK_LOST: return "LOST";
    default: return "UNKNOWN";
  }
}

// JSON has no NaN: unknown accuracies become null.
std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  uavloc::ShutdownSignal shutdown;
  CLI::App app{"uavloc-test-pose-dump: prints DronePose samples as JSON lines (a test helper)."};
  int domain = 0;
  double duration_s = 0;
  app.add_option("--domain", domain, "DDS domain id")->required()->check(uavloc::cli::range(0, 232));
  app.add_option("--duration-s", duration_s, "Stop after this many seconds (0: until SIGTERM)")
      ->check(uavloc::cli::non_negative());
  CLI11_PARSE(app, argc, argv);
  uavloc::setup_logging("warn", "pose-dump");  // logs on stderr: stdout is the JSON stream
  return uavloc::run_main("pose-dump", [&] {
    using namespace uavloc;
    dds::Participant participant(static_cast<dds_domainid_t>(domain));
    dds::Subscription<uavloc_DronePose> poses(participant);
    std::printf("{\"event\":\"ready\"}\n");
    std::fflush(stdout);
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration_s);
    while (!shutdown.requested() && (duration_s == 0 || std::chrono::steady_clock::now() < end)) {
      poses.reader.take([](const dds::Sample<uavloc_DronePose>& s) {
        if (!s.info.valid_data) return;
        const auto& p = s.data;
        std::printf(
            "{\"drone_id\":\"%s\",\"stamp_ns\":%lld,\"x_m\":%s,\"y_m\":%s,\"z_m\":%s,\"lat_deg\":%s,\"lon_deg\":%s,"
            "\"alt_amsl_m\":%s,\"alt_rel_m\":%s,\"vx_mps\":%s,\"vy_mps\":%s,\"vz_mps\":%s,\"fix_type\":%u,"
            "\"h_acc_m\":%s,\"v_acc_m\":%s,\"link\":\"%s\",\"usable\":%s,\"armed\":%s,\"seq\":%u}\n",
            p.drone_id, static_cast<long long>(p.stamp_ns), num(p.x_m).c_str(), num(p.y_m).c_str(), num(p.z_m).c_str(),
            num(p.lat_deg).c_str(), num(p.lon_deg).c_str(), num(p.alt_amsl_m).c_str(), num(p.alt_rel_m).c_str(),
            num(p.vx_mps).c_str(), num(p.vy_mps).c_str(), num(p.vz_mps).c_str(), p.fix_type, num(p.h_acc_m).c_str(),
            num(p.v_acc_m).c_str(), link_name(p.link), p.usable ? "true" : "false", p.armed ? "true" : "false", p.seq);
      });
      std::fflush(stdout);
      shutdown.wait_for(std::chrono::milliseconds(20));
    }
    return EXIT_SUCCESS;
  });
}
