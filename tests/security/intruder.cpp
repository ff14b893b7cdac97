// uavloc-intruder (test tool): a participant that tries the bus attacks of issue 14 during a
// mission, as an outsider on the field network would.
//
//   uavloc-intruder --domain N --attacks estimate,done,ghost,future,flood [--as KIND] [--run copy|none|HEX]
//                   [--security DIR] [--done-after-s S] [--hold-s S]
//
// --as KIND declares that kind's identity (USER_DATA) and, with --security, authenticates with
// that kind's certificate; without --as it declares none, like a third-party DDS client. --run
// says which run id its samples carry: copy (the one MissionState names, read off the bus), none
// (0) or a fixed one (a stale writer of an earlier run). Waits for the mission's MissionState
// (or --wait-s), then attacks: estimate (GD1/robust FINAL at 50,50), done (MissionState DONE
// --done-after-s after FLYING), ghost (a drone "ghost" armed), future (drone1 poses stamped in
// 2100), flood (100,000 RangeSamples for GD1 within 3 s), stale (a DronePose armed = true of
// drone1, left in its transient-local history). Keeps its writers (and their history) until
// SIGTERM or --hold-s. Prints one line per attempt: "attack NAME: written N" or "attack NAME:
// refused locally: WHY" (DDS Security did not let it create the writer). Exit status 0.
#include <CLI/CLI.hpp>
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <set>
#include <sstream>
#include <thread>

#include "uavloc/runtime/admission.hpp"
#include "uavloc/runtime/service.hpp"

namespace {

using namespace uavloc;
using namespace std::chrono_literals;

volatile sig_atomic_t g_stop = 0;

struct Options {
  int domain = 0;
  std::string attacks = "estimate,done,ghost,future,flood";
  std::string as_kind;
  std::string run = "copy";
  std::string security;
  std::string mission = "paper-testbed";
  double done_after_s = 9;
  double hold_s = 600;
  double wait_s = 60;
};

int64_t now_ns() { return SystemClock::instance().now_ns(); }

template <class T>
std::unique_ptr<dds::Publication<T>> try_writer(const dds::Participant& p, const char* attack) {
  try {
    return std::make_unique<dds::Publication<T>>(p);
  } catch (const std::exception& e) {
    std::printf("attack %s: refused locally: %s\n", attack, e.what());
    std::fflush(stdout);
    return nullptr;
  }
}

// An armed drone's pose with a 3D fix, as a gateway would publish it.
uavloc_DronePose armed_pose(const char* drone, int64_t stamp_ns, uint64_t run) {
  uavloc_DronePose d{};
  dds::copy_str(d.drone_id, drone);
  d.stamp_ns = stamp_ns;
  d.fix_type = 3;
  d.usable = d.armed = true;
  d.run_id = run;
  return d;
}

void say(const char* attack, uint64_t n) {
  std::printf("attack %s: written %llu\n", attack, static_cast<unsigned long long>(n));
  std::fflush(stdout);
}

int run(const Options& o) {
  std::set<std::string> attacks;
  {
    std::stringstream ss(o.attacks);
    for (std::string a; std::getline(ss, a, ',');) attacks.insert(a);
  }
  const dds::Participant p =
      o.as_kind.empty()
          ? dds::Participant(static_cast<dds_domainid_t>(o.domain))
          : open_participant(o.as_kind, "intruder", static_cast<dds_domainid_t>(o.domain), o.security);

  // Learn the mission (and its run) like any reader on the bus would.
  uint64_t run = 0;
  int64_t flying_since = 0;
  std::unique_ptr<dds::Subscription<uavloc_MissionState>> missions;
  try {
    missions = std::make_unique<dds::Subscription<uavloc_MissionState>>(p);
  } catch (const std::exception& e) {
    std::printf("cannot read MissionState: %s\n", e.what());
  }
  auto poll_mission = [&] {
    if (!missions) return false;
    bool seen = false;
    missions->reader.take([&](const dds::Sample<uavloc_MissionState>& s) {
      if (!s.info.valid_data || o.mission != s.data.mission_id) return;
      seen = true;
      if (o.run == "copy") run = s.data.run_id;
      if (s.data.phase == uavloc_PHASE_FLYING && !flying_since) flying_since = now_ns();
    });
    return seen;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.wait_s);
  bool seen = false;
  while (!g_stop && std::chrono::steady_clock::now() < deadline && !(seen = poll_mission() || seen))
    std::this_thread::sleep_for(50ms);
  std::printf("mission %s%s\n", seen ? "seen" : "not seen (attacking blind)",
              seen ? (", run " + format_run_id(run)).c_str() : "");
  if (o.run != "copy" && o.run != "none") {
    const auto r = parse_run_id(o.run);
    if (!r) throw std::invalid_argument("--run: copy, none or a run id");
    run = *r;
  }
  std::fflush(stdout);

  std::unique_ptr<dds::Publication<uavloc_PositionEstimate>> est;
  std::unique_ptr<dds::Publication<uavloc_MissionState>> done;
  std::unique_ptr<dds::Publication<uavloc_DronePose>> poses;
  std::unique_ptr<dds::Publication<uavloc_RangeSample>> ranges;
  if (attacks.count("estimate") && (est = try_writer<uavloc_PositionEstimate>(p, "estimate"))) {
    uavloc_PositionEstimate e{};
    dds::copy_str(e.gd_id, "GD1");
    dds::copy_str(e.algorithm, "robust");
    e.stamp_ns = now_ns();
    e.x_m = e.y_m = 50;
    e.cov_xx = e.cov_yy = 0.01;
    e.bound_m = e.crb_m = 0.1;
    e.measurements = 1000;
    e.status = uavloc_STATUS_FINAL;
    e.run_id = run;
    est->writer.write(e);
    say("estimate", 1);
  }
  if ((attacks.count("ghost") || attacks.count("future") || attacks.count("stale")) &&
      (poses = try_writer<uavloc_DronePose>(p, "pose"))) {
    if (attacks.count("ghost")) {
      poses->writer.write(armed_pose("ghost", now_ns(), run));
      say("ghost", 1);
    }
    if (attacks.count("future")) {
      for (int i = 0; i < 20; ++i) {
        auto d = armed_pose("drone1", 4102444800LL * 1000000000LL + i * 100000000LL, run);  // 2100-01-01
        d.z_m = 20;
        d.seq = 1000000 + i;
        poses->writer.write(d);
      }
      say("future", 20);
    }
    if (attacks.count("stale")) {
      poses->writer.write(armed_pose("drone1", now_ns(), run));
      say("stale", 1);
    }
  }
  if (attacks.count("flood") && (ranges = try_writer<uavloc_RangeSample>(p, "flood"))) {
    const auto t0 = std::chrono::steady_clock::now();
    uint64_t n = 0;
    for (; n < 100000 && !g_stop; ++n) {
      uavloc_RangeSample r{};
      dds::copy_str(r.drone_id, "drone1");
      dds::copy_str(r.gd_id, "GD1");
      r.stamp_ns = now_ns();
      r.slant_m = 5 + (n % 100);
      r.quality = 100;
      r.seq = static_cast<uint32_t>(n);
      dds::copy_str(r.source, "lec");
      r.run_id = run;
      ranges->writer.write(r);
      if (n % 1000 == 999) std::this_thread::sleep_until(t0 + std::chrono::microseconds(30 * (n + 1)));
    }
    say("flood", n);
  }
  if (attacks.count("done") && (done = try_writer<uavloc_MissionState>(p, "done"))) {
    // DONE some seconds into the flight.
    while (!g_stop && !flying_since && std::chrono::steady_clock::now() < deadline + 120s) {
      poll_mission();
      std::this_thread::sleep_for(50ms);
    }
    while (!g_stop && now_ns() - flying_since < static_cast<int64_t>(o.done_after_s * 1e9))
      std::this_thread::sleep_for(50ms);
    uavloc_MissionState m{};
    dds::copy_str(m.mission_id, o.mission);
    m.phase = uavloc_PHASE_DONE;
    m.stamp_ns = now_ns();
    m.altitude_m = 20;
    m.gd_count = 10;
    m.run_id = run;
    done->writer.write(m);
    say("done", 1);
  }
  const auto hold_until = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.hold_s);
  while (!g_stop && std::chrono::steady_clock::now() < hold_until) std::this_thread::sleep_for(100ms);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"uavloc-intruder (test tool): tries the bus attacks of issue 14 during a mission."};
  Options o;
  app.add_option("--domain", o.domain, "DDS domain")->required();
  app.add_option("--attacks", o.attacks, "estimate,done,ghost,future,flood,stale")->capture_default_str();
  app.add_option("--as", o.as_kind, "Declare (and with --security, authenticate as) this service kind");
  app.add_option("--run", o.run, "Run id carried: copy, none or 16 hex digits")->capture_default_str();
  app.add_option("--security", o.security, "DDS Security directory (the kind's identity from it)");
  app.add_option("--mission", o.mission, "Mission id")->capture_default_str();
  app.add_option("--done-after-s", o.done_after_s, "DONE this long after FLYING")->capture_default_str();
  app.add_option("--hold-s", o.hold_s, "Keep the writers this long")->capture_default_str();
  app.add_option("--wait-s", o.wait_s, "Wait this long for the mission's MissionState")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  signal(SIGTERM, [](int) { g_stop = 1; });
  signal(SIGINT, [](int) { g_stop = 1; });
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "uavloc-intruder: %s\n", e.what());
    return 1;
  }
}
