// uavloc-localizer as separate processes over real DDS (loopback), against a recorded synthetic
// flight published by this test (noisy ranges, seeded):
// - Restart: a localizer SIGKILLed mid-mission and started again rebuilds from the writers'
//   transient-local history and publishes the same FINAL estimates (every GD x algorithm, bit for
//   bit) as an uninterrupted localizer in another domain fed the same flight.
// - Shards: localizers with --shard 0/2 and 1/2 together publish exactly the single localizer's
//   FINAL estimates, each GD from exactly one shard.
// Domains 85-88 (issue 6's range 80-89; test_localizer_service uses 80-84).
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <tuple>

#include "uavloc/localization/algorithm.hpp"
#include "uavloc/runtime/clock.hpp"
#include "uavloc/runtime/config.hpp"
#include "uavloc/runtime/service.hpp"
#include "uavloc/runtime/topics.hpp"

extern char** environ;

namespace uavloc {
namespace {

using namespace std::chrono_literals;

class Process {
 public:
  explicit Process(std::vector<std::string> args) {
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, argv[0], nullptr, nullptr, argv.data(), environ) != 0) pid_ = -1;
  }
  ~Process() { kill_now(); }
  pid_t pid() const { return pid_; }
  void kill_now() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
  }

 private:
  pid_t pid_ = -1;
};

std::unique_ptr<Process> localizer(dds_domainid_t domain, const std::string& id,
                                   std::vector<std::string> extra = {}) {
  std::vector<std::string> args{UAVLOC_LOCALIZER_EXE, "--domain", std::to_string(domain),
                                "--service-id", id, "--log-level", "warn"};
  args.insert(args.end(), extra.begin(), extra.end());
  return std::make_unique<Process>(args);
}

// The scan pattern of the default testbed, a pose every 100 ms (1 m), ranges between poses with
// N(0, 5 cm) noise: published in two halves.
struct Flight {
  struct Pose {
    int64_t t;
    Eigen::Vector3d p;
  };
  struct Range {
    int64_t t;
    std::string gd;
    double s;
  };
  std::vector<Pose> poses;
  std::vector<Range> ranges;
};

Flight make_flight(const config::StationConfig& cfg) {
  Flight f;
  std::vector<Eigen::Vector3d> w;
  bool up = true;
  for (double x = -20; x <= 80 + 1e-9; x += 10) {
    for (int i = 0; i <= 100; ++i) w.emplace_back(x, up ? -50 + i : 50 - i, 21);
    if (x + 10 <= 80 + 1e-9)
      for (int i = 1; i < 10; ++i) w.emplace_back(x + i, up ? 50 : -50, 21);
    up = !up;
  }
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0, 0.05);
  const int64_t t0 = SystemClock::instance().now_ns() - 300 * kNsPerSec;
  for (size_t i = 0; i < w.size(); ++i) {
    const int64_t t = t0 + static_cast<int64_t>(i) * 100'000'000;
    f.poses.push_back({t, w[i]});
    if (i + 1 == w.size()) break;
    const Eigen::Vector3d mid = (w[i] + w[i + 1]) / 2;
    for (const auto& g : cfg.gd()) {
      const Eigen::Vector3d gd(g.x_m(), g.y_m(), config::gd_height_m(cfg, g));
      if ((mid - gd).norm() > 60) continue;
      f.ranges.push_back({t + 50'000'000, g.id(), (mid - gd).norm() + noise(rng)});
    }
  }
  return f;
}

// A publisher of the flight into one domain; it keeps its writers (the transient-local history)
// alive as long as it lives.
class FlightPublisher {
 public:
  explicit FlightPublisher(dds_domainid_t domain)
      : p_(uavloc::open_participant("replay", "scaleout-driver", domain)), poses_(p_), ranges_(p_), mission_(p_) {}
  dds::Participant& participant() { return p_; }

  // Publishes poses and ranges with stamps in [from, to) of the flight.
  void publish(const Flight& f, double from, double to) {
    const auto n_p = f.poses.size(), n_r = f.ranges.size();
    for (size_t i = static_cast<size_t>(from * n_p); i < static_cast<size_t>(to * n_p); ++i) {
      uavloc_DronePose dp{};
      dds::copy_str(dp.drone_id, "drone1");
      dp.stamp_ns = f.poses[i].t;
      dp.x_m = f.poses[i].p.x();
      dp.y_m = f.poses[i].p.y();
      dp.z_m = f.poses[i].p.z();
      dp.fix_type = 3;
      dp.link = uavloc_LINK_OK;
      dp.usable = true;
      dp.seq = static_cast<uint32_t>(i);
      poses_.writer.write(dp);
    }
    for (size_t i = static_cast<size_t>(from * n_r); i < static_cast<size_t>(to * n_r); ++i) {
      uavloc_RangeSample r{};
      dds::copy_str(r.drone_id, "drone1");
      dds::copy_str(r.gd_id, f.ranges[i].gd);
      r.stamp_ns = f.ranges[i].t;
      r.slant_m = f.ranges[i].s;
      r.quality = 100;
      r.seq = static_cast<uint32_t>(i);
      dds::copy_str(r.source, "test");
      ranges_.writer.write(r);
    }
  }
  // Stamped as the survey stamps a phase change: FLYING at take-off, DONE after the landing.
  void phase(const config::StationConfig& cfg, uavloc_MissionPhase ph, const Flight& f) {
    uavloc_MissionState ms{};
    dds::copy_str(ms.mission_id, cfg.mission().mission_id());
    ms.phase = ph;
    ms.stamp_ns = ph == uavloc_PHASE_DONE ? f.poses.back().t + 1'000'000'000 : f.poses.front().t;
    ms.gamma_d_m = config::gamma_d_m(cfg);
    mission_.writer.write(ms);
  }

 private:
  dds::Participant p_;
  dds::Publication<uavloc_DronePose> poses_;
  dds::Publication<uavloc_RangeSample> ranges_;
  dds::Publication<uavloc_MissionState> mission_;
};

using Key = std::pair<std::string, std::string>;  // gd, algorithm

// Collects estimates in one domain until `done` or the deadline.
class Collector {
 public:
  explicit Collector(dds::Participant& p) : sub_(p), health_(p), ws_(p), rc_(sub_.reader.handle()) {
    ws_.attach(rc_.handle(), 1);
  }
  std::map<Key, uavloc_PositionEstimate> latest;
  // The localizers' association counters (ServiceHealth), printed when a comparison fails.
  std::string counters() {
    std::string out;
    health_.reader.read([&](const dds::Sample<uavloc_ServiceHealth>& s) {
      if (!s.info.valid_data) return;
      out += std::string(s.data.service_id) + ":";
      for (uint32_t i = 0; i < s.data.counters._length; ++i) {
        const auto& c = s.data.counters._buffer[i];
        if (c.value && (std::string(c.name).rfind("rejected_", 0) == 0 || std::string(c.name) == "measurements" ||
                        std::string(c.name).rfind("other_", 0) == 0 || std::string(c.name).rfind("foreign_", 0) == 0 ||
                        std::string(c.name) == "ranges" || std::string(c.name) == "poses"))
          out += " " + std::string(c.name) + "=" + std::to_string(c.value);
      }
      out += "\n";
    });
    return out;
  }
  template <class Pred>
  bool wait(Pred done, std::chrono::seconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!done(latest) && std::chrono::steady_clock::now() < deadline) {
      ws_.wait(200ms);
      sub_.reader.take([&](const dds::Sample<uavloc_PositionEstimate>& s) {
        if (s.info.valid_data) latest[{s.data.gd_id, s.data.algorithm}] = s.data;
      });
    }
    return done(latest);
  }

 private:
  dds::Subscription<uavloc_PositionEstimate> sub_;
  dds::Subscription<uavloc_ServiceHealth> health_;
  dds::WaitSet ws_;
  dds::ReadCondition rc_;
};

// The localizer's default set: every registered algorithm.
size_t algorithm_count() { return localization::algorithms().size(); }

auto all_final(size_t gds) {
  return [gds](const std::map<Key, uavloc_PositionEstimate>& m) {
    if (m.size() != gds * algorithm_count()) return false;
    for (const auto& [k, e] : m)
      if (e.status != uavloc_STATUS_FINAL && e.status != uavloc_STATUS_FAILED) return false;
    return true;
  };
}

void expect_same(const std::map<Key, uavloc_PositionEstimate>& a,
                 const std::map<Key, uavloc_PositionEstimate>& b) {
  ASSERT_EQ(a.size(), b.size());
  size_t localized = 0;
  for (const auto& [k, ea] : a) {
    ASSERT_TRUE(b.count(k)) << k.first << " " << k.second;
    const auto& eb = b.at(k);
    EXPECT_EQ(ea.status, eb.status) << k.first << " " << k.second;
    if (ea.status == uavloc_STATUS_FINAL) {
      ++localized;
      EXPECT_EQ(ea.x_m, eb.x_m) << k.first << " " << k.second;
      EXPECT_EQ(ea.y_m, eb.y_m) << k.first << " " << k.second;
      EXPECT_EQ(ea.bound_m, eb.bound_m) << k.first << " " << k.second;
      EXPECT_EQ(ea.measurements, eb.measurements) << k.first << " " << k.second;
    } else {
      EXPECT_STREQ(ea.reason, eb.reason) << k.first << " " << k.second;
    }
  }
  EXPECT_GT(localized, a.size() / 2);  // the comparison is about real estimates
}

TEST(LocalizerScaleOut, RestartAfterSigkillGivesTheUninterruptedFinals) {
  const auto cfg = config::load("");
  const Flight f = make_flight(cfg);
  const size_t gds = static_cast<size_t>(cfg.gd_size());

  // Uninterrupted reference (domain 85).
  FlightPublisher ref_pub(85);
  Collector ref(ref_pub.participant());
  ref_pub.phase(cfg, uavloc_PHASE_FLYING, f);
  ref_pub.publish(f, 0, 1);
  ref_pub.phase(cfg, uavloc_PHASE_DONE, f);
  auto ref_loc = localizer(85, "ref-localizer");
  ASSERT_TRUE(ref.wait(all_final(gds), 60s)) << ref.latest.size() << " estimates";

  // Interrupted (domain 86): half the flight, wait for provisional estimates, SIGKILL.
  FlightPublisher pub(86);
  Collector col(pub.participant());
  pub.phase(cfg, uavloc_PHASE_FLYING, f);
  pub.publish(f, 0, 0.5);
  auto first = localizer(86, "restarted-localizer");
  ASSERT_TRUE(col.wait(
      [](const auto& m) {
        for (const auto& [k, e] : m)
          if (e.status == uavloc_STATUS_PROVISIONAL) return true;
        return false;
      },
      60s));
  first->kill_now();
  pub.publish(f, 0.5, 1);
  pub.phase(cfg, uavloc_PHASE_DONE, f);
  col.latest.clear();  // only what the restarted process publishes counts
  auto second = localizer(86, "restarted-localizer");
  ASSERT_TRUE(col.wait(all_final(gds), 60s)) << col.latest.size() << " estimates";
  expect_same(ref.latest, col.latest);
}

TEST(LocalizerScaleOut, TwoShardsTogetherEqualOneLocalizer) {
  const auto cfg = config::load("");
  const Flight f = make_flight(cfg);
  const size_t gds = static_cast<size_t>(cfg.gd_size());

  FlightPublisher ref_pub(87);
  Collector ref(ref_pub.participant());
  ref_pub.phase(cfg, uavloc_PHASE_FLYING, f);
  ref_pub.publish(f, 0, 1);
  ref_pub.phase(cfg, uavloc_PHASE_DONE, f);
  auto single = localizer(87, "single-localizer");

  FlightPublisher pub(88);
  Collector col(pub.participant());
  pub.phase(cfg, uavloc_PHASE_FLYING, f);
  pub.publish(f, 0, 1);
  pub.phase(cfg, uavloc_PHASE_DONE, f);
  auto s0 = localizer(88, "shard-0", {"--shard", "0/2"});
  auto s1 = localizer(88, "shard-1", {"--shard", "1/2"});
  ASSERT_TRUE(ref.wait(all_final(gds), 60s)) << ref.latest.size() << " estimates";
  ASSERT_TRUE(col.wait(all_final(gds), 60s)) << col.latest.size() << " estimates";
  expect_same(ref.latest, col.latest);
  if (::testing::Test::HasFailure()) std::printf("single:\n%sshards:\n%s", ref.counters().c_str(), col.counters().c_str());
}

}  // namespace
}  // namespace uavloc
