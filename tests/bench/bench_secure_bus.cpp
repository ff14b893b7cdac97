// bench_secure_bus: the cost of DDS Security on the uavloc bus (a benchmark: prints figures).
//
//   bench_secure_bus [--security DIR] [--n 3000] [--domain 73] [--size-hz 0]
//
// Two processes on loopback, with the project's types and QoS: a "replay" identity publishes a
// RangeSample, a "localizer" identity answers each with a PositionEstimate; the round trip is timed
// per sample (one in flight at a time) and the CPU time of both processes is summed. Run it once
// without and once with --security (tests/bench/secure_bus.sh does both and prints the table).
#include <CLI/CLI.hpp>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "uavloc/runtime/service.hpp"

namespace {

using namespace uavloc;
using clk = std::chrono::steady_clock;

double cpu_s(int who) {
  rusage u{};
  getrusage(who, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

int echo(int domain, const std::string& sec, int n) {
  const dds::Participant p = open_participant("localizer", "bench-echo", domain, sec);
  dds::Subscription<uavloc_RangeSample> in(p);
  dds::Publication<uavloc_PositionEstimate> out(p);
  dds::WaitSet ws(p);
  dds::ReadCondition rc(in.reader.handle());
  ws.attach(rc.handle(), 1);
  int seen = 0;
  const auto deadline = clk::now() + std::chrono::seconds(120);
  while (seen < n && clk::now() < deadline) {
    ws.wait(std::chrono::milliseconds(200));
    in.reader.take([&](const dds::Sample<uavloc_RangeSample>& s) {
      if (!s.info.valid_data) return;
      uavloc_PositionEstimate e{};
      dds::copy_str(e.gd_id, s.data.gd_id);
      dds::copy_str(e.algorithm, "lsq");
      e.measurements = s.data.seq;
      e.stamp_ns = s.data.stamp_ns;
      out.writer.write(e);
      ++seen;
    });
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // let the last answer go out
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_secure_bus: RangeSample -> PositionEstimate round trip, unsecured or with DDS Security"};
  std::string sec;
  int n = 3000, domain = 73;
  app.add_option("--security", sec, "Key directory's bus/ (deploy/uavloc certs); unsecured without");
  app.add_option("--n", n, "Round trips")->capture_default_str();
  app.add_option("--domain", domain, "DDS domain")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  const double cpu0 = cpu_s(RUSAGE_SELF);
  const pid_t child = fork();
  if (child == 0) _exit(echo(domain, sec, n));

  const dds::Participant p = open_participant("replay", "bench-ping", domain, sec);
  dds::Publication<uavloc_RangeSample> out(p);
  dds::Subscription<uavloc_PositionEstimate> in(p);
  dds::WaitSet ws(p);
  dds::ReadCondition rc(in.reader.handle());
  ws.attach(rc.handle(), 1);
  // Wait for the echo to match both ways.
  const auto t_match = clk::now();
  while ((out.writer.matched() < 1 || in.reader.matched() < 1) && clk::now() - t_match < std::chrono::seconds(30))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const double match_s = std::chrono::duration<double>(clk::now() - t_match).count();
  std::vector<double> rtt_us;
  rtt_us.reserve(n);
  const auto t0 = clk::now();
  for (int i = 0; i < n; ++i) {
    uavloc_RangeSample r{};
    dds::copy_str(r.drone_id, "drone1");
    dds::copy_str(r.gd_id, "GD" + std::to_string(1 + i % 10));
    r.slant_m = 20;
    r.seq = static_cast<uint32_t>(i);
    const auto sent = clk::now();
    out.writer.write(r);
    bool back = false;
    while (!back && clk::now() - sent < std::chrono::seconds(5)) {
      ws.wait(std::chrono::milliseconds(100));
      in.reader.take([&](const dds::Sample<uavloc_PositionEstimate>& s) {
        if (s.info.valid_data && s.data.measurements == static_cast<uint32_t>(i)) back = true;
      });
    }
    if (!back) {
      std::fprintf(stderr, "bench_secure_bus: no answer to sample %d\n", i);
      break;
    }
    rtt_us.push_back(std::chrono::duration<double, std::micro>(clk::now() - sent).count());
  }
  const double wall_s = std::chrono::duration<double>(clk::now() - t0).count();
  int status = 0;
  waitpid(child, &status, 0);
  const double cpu = cpu_s(RUSAGE_SELF) - cpu0 + cpu_s(RUSAGE_CHILDREN);
  if (rtt_us.empty()) return 1;
  std::sort(rtt_us.begin(), rtt_us.end());
  auto q = [&](double f) { return rtt_us[std::min(rtt_us.size() - 1, static_cast<size_t>(f * rtt_us.size()))]; };
  std::printf("%-10s round trips %zu  median %.0f us  p95 %.0f us  p99 %.0f us  CPU %.0f us per round trip "
              "(both processes)  discovery+match %.2f s\n",
              sec.empty() ? "unsecured" : "secured", rtt_us.size(), q(0.5), q(0.95), q(0.99),
              1e6 * cpu / static_cast<double>(rtt_us.size()), match_s);
  (void)wall_s;
  return rtt_us.size() == static_cast<size_t>(n) ? 0 : 1;
}
