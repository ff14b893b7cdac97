// uavloc-localizer as a process against real DDS on loopback: a flight is published first (so the
// localizer joins late and must rebuild it from the transient-local history), then the localizer
// starts and must publish FINAL for every heard GD, FAILED for the unheard one, and stop cleanly
// on SIGTERM.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <map>

#include "scan_fixture.hpp"
#include "uavloc/runtime/clock.hpp"
#include "uavloc/runtime/config.hpp"
#include "uavloc/runtime/service.hpp"
#include "uavloc/runtime/topics.hpp"

extern char** environ;

namespace uavloc {
namespace {

using namespace std::chrono_literals;

// Domains 80-84 (issue 6's range; the multi-process localizer test uses 85-89).
dds_domainid_t test_domain() { return static_cast<dds_domainid_t>(80 + getpid() % 5); }

// The embedded testbed plus a GD far outside the scanned area: it can never be localized.
std::string write_config() {
  const std::string path =
      ::testing::TempDir() + "localizer-test-" + std::to_string(getpid()) + ".pbtxt";
  std::ofstream out(path);
  out << config::embedded_default_text()
      << "\ngd { id: \"GD11\" uwb_address: 0x1A0B x_m: 500 y_m: 500 }\n";
  return path;
}

class Process {
 public:
  explicit Process(std::vector<std::string> args) {
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, argv[0], nullptr, nullptr, argv.data(), environ) != 0) pid_ = -1;
  }
  ~Process() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  pid_t pid() const { return pid_; }
  // SIGTERM, then the exit status (or -1 when it did not exit within the timeout).
  int terminate(std::chrono::milliseconds timeout) {
    kill(pid_, SIGTERM);
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    int status = 0;
    while (std::chrono::steady_clock::now() < deadline) {
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      usleep(10'000);
    }
    return -1;
  }

 private:
  pid_t pid_ = -1;
};

TEST(LocalizerService, LateJoinerLocalizesTheWholeFlightAndFinalizes) {
  const auto cfg = config::load("");
  // Stands in for a whole flight, as a replay does (the access table lets replay write every topic).
  const dds::Participant p = uavloc::open_participant("replay", "test-localizer-service", test_domain());
  dds::Publication<uavloc_DronePose> poses(p);
  dds::Publication<uavloc_RangeSample> ranges(p);
  dds::Publication<uavloc_MissionState> mission(p);
  dds::Subscription<uavloc_PositionEstimate> estimates(p);
  dds::Subscription<uavloc_ServiceHealth> health(p);

  // The flight: a pose every 100 ms along the scan pattern, ranges halfway between poses.
  std::map<std::string, Eigen::Vector3d> truth;
  for (const auto& g : cfg.gd()) truth[g.id()] = {g.x_m(), g.y_m(), config::gd_height_m(cfg, g)};
  const auto waypoints = localization::testing::scan_waypoints();
  const int64_t t0 = SystemClock::instance().now_ns() - 200 * kNsPerSec;
  uint32_t seq = 0;
  for (size_t i = 0; i < waypoints.size(); ++i) {
    const int64_t t = t0 + static_cast<int64_t>(i) * 100'000'000;
    uavloc_DronePose dp{};
    dds::copy_str(dp.drone_id, "drone1");
    dp.stamp_ns = t;
    dp.x_m = waypoints[i].x();
    dp.y_m = waypoints[i].y();
    dp.z_m = waypoints[i].z();
    dp.fix_type = 3;
    dp.link = uavloc_LINK_OK;
    dp.usable = true;
    dp.seq = static_cast<uint32_t>(i);
    poses.writer.write(dp);
    if (i + 1 == waypoints.size()) break;
    const Eigen::Vector3d mid = (waypoints[i] + waypoints[i + 1]) / 2;
    for (const auto& [id, gd] : truth) {
      if ((mid - gd).norm() > 60) continue;
      uavloc_RangeSample r{};
      dds::copy_str(r.drone_id, "drone1");
      dds::copy_str(r.gd_id, id);
      r.stamp_ns = t + 50'000'000;
      r.slant_m = (mid - gd).norm();
      r.quality = 100;
      r.seq = seq++;
      dds::copy_str(r.source, "test");
      ranges.writer.write(r);
    }
  }
  // Ranges to a GD the station does not know: rejected and counted.
  for (int k = 0; k < 3; ++k) {
    uavloc_RangeSample r{};
    dds::copy_str(r.drone_id, "drone1");
    dds::copy_str(r.gd_id, "GD99");
    r.stamp_ns = t0 + 1'000'000'000 + k;
    r.slant_m = 30;
    ranges.writer.write(r);
  }
  uavloc_MissionState ms{};
  dds::copy_str(ms.mission_id, cfg.mission().mission_id());
  ms.phase = uavloc_PHASE_DONE;
  mission.writer.write(ms);

  const std::string config_path = write_config();
  Process localizer({UAVLOC_LOCALIZER_EXE, "--config", config_path, "--domain",
                     std::to_string(test_domain()), "--service-id", "test-localizer",
                     "--log-level", "info", "--algorithms", "lsq"});
  ASSERT_GT(localizer.pid(), 0);

  std::map<std::string, uavloc_PositionEstimate> latest;
  auto all_final = [&] {
    if (latest.size() != truth.size() + 1) return false;
    for (const auto& [id, e] : latest)
      if (e.status != uavloc_STATUS_FINAL && e.status != uavloc_STATUS_FAILED) return false;
    return true;
  };
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  dds::WaitSet ws(p);
  dds::ReadCondition rc(estimates.reader.handle());
  ws.attach(rc.handle(), 1);
  while (!all_final() && std::chrono::steady_clock::now() < deadline) {
    ws.wait(200ms);
    estimates.reader.take([&](const dds::Sample<uavloc_PositionEstimate>& s) {
      if (s.info.valid_data) latest[s.data.gd_id] = s.data;
    });
  }
  ASSERT_TRUE(all_final()) << latest.size() << " GDs seen";
  for (const auto& [id, gd] : truth) {
    const auto& e = latest.at(id);
    EXPECT_EQ(e.status, uavloc_STATUS_FINAL) << id << ": " << e.reason;
    EXPECT_STREQ(e.algorithm, "lsq");
    EXPECT_LT(std::hypot(e.x_m - gd.x(), e.y_m - gd.y()), 1e-6) << id;
    EXPECT_DOUBLE_EQ(e.z_m, gd.z());
    EXPECT_GT(e.measurements, 100u) << id;
    EXPECT_TRUE(std::isfinite(e.bound_m) && std::isfinite(e.cov_xx)) << id;
  }
  const auto& far = latest.at("GD11");
  EXPECT_EQ(far.status, uavloc_STATUS_FAILED);
  EXPECT_STREQ(far.reason, "no measurements");
  EXPECT_TRUE(std::isnan(far.x_m));

  // Health counters (published at 1 Hz: wait for one that has seen the whole flight).
  std::map<std::string, uint64_t> counters;
  const auto health_deadline = std::chrono::steady_clock::now() + 10s;
  while (counters["measurements"] < seq && std::chrono::steady_clock::now() < health_deadline) {
    health.reader.take([&](const dds::Sample<uavloc_ServiceHealth>& s) {
      if (!s.info.valid_data || std::string(s.data.service_id) != "test-localizer") return;
      for (uint32_t i = 0; i < s.data.counters._length; ++i)
        counters[s.data.counters._buffer[i].name] = s.data.counters._buffer[i].value;
    });
    usleep(50'000);
  }
  EXPECT_EQ(counters["poses"], waypoints.size());
  EXPECT_EQ(counters["ranges"], seq + 3);
  EXPECT_EQ(counters["measurements"], seq);
  EXPECT_EQ(counters["rejected_unknown_gd"], 3u);
  for (const char* reason : {"bad_slant", "too_old", "pose_gap", "unusable_pose", "no_pose"})
    EXPECT_EQ(counters[std::string("rejected_") + reason], 0u) << reason;
  EXPECT_GE(counters["estimates_published"], truth.size() + 1);

  EXPECT_EQ(localizer.terminate(5s), EXIT_SUCCESS);
  std::remove(config_path.c_str());
}

}  // namespace
}  // namespace uavloc
