// The real uavloc-gateway-uwb executable against the simulated tag, read back over DDS
// (loopback, CYCLONEDDS_URI from ctest) in each mode: RangeSample content, health counters,
// garbage mid-stream, unknown GDs, and a clean SIGTERM that leaves the tag in TLV mode.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <map>
#include <thread>

#include "test_helpers.hpp"
#include "uavloc/runtime/clock.hpp"
#include "uavloc/runtime/topics.hpp"
#include "uwb_tag.hpp"

extern char** environ;

namespace uavloc::uwb {
namespace {

using namespace std::chrono_literals;
using testing::pump_until;

// A child process, killed if the test ends before it exited.
class Child {
 public:
  explicit Child(std::vector<std::string> args) {
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, argv[0], nullptr, nullptr, argv.data(), environ) != 0) pid_ = -1;
  }
  ~Child() {
    if (pid_ > 0 && !status_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  pid_t pid() const { return pid_; }
  // Waits up to `timeout` for the exit; returns the wait status if it exited.
  std::optional<int> wait(std::chrono::milliseconds timeout) {
    pump_until([&] { return poll(); }, [] { std::this_thread::sleep_for(10ms); }, timeout);
    return status_;
  }

 private:
  bool poll() {
    int st = 0;
    if (!status_ && ::waitpid(pid_, &st, WNOHANG) == pid_) status_ = st;
    return status_.has_value();
  }
  pid_t pid_ = -1;
  std::optional<int> status_;
};

// DDS domains 60-69 are this module's (ctest runs tests of several modules in parallel).
int test_domain(int offset) { return 60 + static_cast<int>((getpid() + offset) % 10); }

struct ProcessCase {
  std::string mode;        // --mode
  std::string source;      // RangeSample.source
  bool garbage = false;    // inject garbage mid-stream
  bool allow_unknown = false;
};

class GatewayModes : public ::testing::TestWithParam<ProcessCase> {};

// The real executable against the simulated tag, each mode end to end into RangeSample: content,
// health counters, garbage mid-stream followed by valid data that must still arrive, and a clean
// SIGTERM that leaves the tag in TLV mode.
TEST_P(GatewayModes, PublishesRangeSamplesFromTheSimulatedTagAndStopsCleanly) {
  const ProcessCase& pc = GetParam();
  const int domain = test_domain(pc.garbage ? 3 : pc.allow_unknown ? 5 : 0);
  sim::ShellTag tag(testing::temp_link("gateway-" + pc.mode));
  dds::Participant participant(static_cast<dds_domainid_t>(domain));
  dds::Subscription<uavloc_RangeSample> ranges(participant);
  dds::Subscription<uavloc_ServiceHealth> health(participant);

  // A drone id and service id of our own: other processes on the domain cannot mix in.
  const std::string drone = "uwb-test-drone-" + pc.mode + std::to_string(getpid());
  const std::string service = "uwb-test-" + pc.mode + std::to_string(getpid());
  std::vector<std::string> args{UAVLOC_GATEWAY_UWB_EXE, "--device", tag.link_path(), "--domain",
                                std::to_string(domain), "--service-id", service, "--drone", drone,
                                "--mode", pc.mode, "--poll-hz", "100"};
  if (pc.allow_unknown) args.push_back("--allow-unknown");
  Child gw(args);
  ASSERT_GT(gw.pid(), 0);

  // Per epoch: GD1 (0x1A01), an address no GD has, GD5 (0x1A05) -- the default testbed config.
  const auto epoch = [](int k) {
    return std::vector<sim::AnchorRange>{{0x1A01, 10.0 + k * 0.25}, {0x7777, 3.0}, {0x1A05, 40.0 - k * 0.5}};
  };
  constexpr int kEpochs = 20;
  const size_t per_epoch = pc.allow_unknown ? 3 : 2;
  int sent = 0;
  uint64_t polls_at_emit = 0;
  std::map<uint32_t, uavloc_RangeSample> by_seq;
  std::map<std::string, uint64_t> counters;
  const int64_t t0 = SystemClock::instance().now_ns();
  const bool tlv = pc.mode != "shell";
  const auto step = [&] {
    tag.poll_input();
    // TLV: a new epoch only after the gateway polled the previous one (twice: repeats dropped).
    const bool ready = tlv ? tag.tlv_polled() && (sent == 0 || tag.tlv_requests() >= polls_at_emit + 2)
                           : tag.lec_streaming();
    if (ready && sent < kEpochs) {
      if (pc.garbage && sent == kEpochs / 2) {
        tag.inject(tlv ? std::string("\xFF\x40\x02garbage\x40\x01\x00\x41", 15)
                       : std::string("\x01\xFFgarbage,DIST,9,AN\r\nDIST,2,AN0,1A01,0.00,0.00", 46));
      }
      tag.emit_epoch(epoch(sent++));
      polls_at_emit = tag.tlv_requests();
    }
    ranges.reader.take([&](const dds::Sample<uavloc_RangeSample>& s) {
      if (s.info.valid_data && s.data.drone_id == drone) by_seq[s.data.seq] = s.data;
    });
    health.reader.take([&](const dds::Sample<uavloc_ServiceHealth>& s) {
      if (!s.info.valid_data || s.data.service_id != service) return;
      EXPECT_STREQ(s.data.kind, "gateway-uwb");
      for (uint32_t i = 0; i < s.data.counters._length; ++i) {
        counters[s.data.counters._buffer[i].name] = s.data.counters._buffer[i].value;
      }
    });
    std::this_thread::sleep_for(5ms);
  };
  ASSERT_TRUE(pump_until([&] { return by_seq.size() >= per_epoch * kEpochs; }, step, 30s))
      << "got " << by_seq.size() << " samples, sent " << sent << " epochs";
  ASSERT_EQ(by_seq.size(), per_epoch * kEpochs);
  for (int k = 0; k < kEpochs; ++k) {
    SCOPED_TRACE(k);
    const auto& a = by_seq.at(static_cast<uint32_t>(per_epoch * k));
    const auto& b = by_seq.at(static_cast<uint32_t>(per_epoch * k + per_epoch - 1));
    EXPECT_EQ(a.drone_id, drone);
    EXPECT_STREQ(a.gd_id, "GD1");
    EXPECT_EQ(a.uwb_address, 0x1A01);
    EXPECT_NEAR(a.slant_m, 10.0 + k * 0.25, 1e-9);
    EXPECT_STREQ(b.gd_id, "GD5");
    EXPECT_NEAR(b.slant_m, 40.0 - k * 0.5, 1e-9);
    if (pc.allow_unknown) {
      const auto& u = by_seq.at(static_cast<uint32_t>(per_epoch * k + 1));
      EXPECT_STREQ(u.gd_id, "uwb-7777");
      EXPECT_NEAR(u.slant_m, 3.0, 1e-9);
    }
    for (const auto* s : {&a, &b}) {
      EXPECT_EQ(s->quality, 100);
      EXPECT_EQ(s->source, pc.source);
      EXPECT_GE(s->stamp_ns, t0);  // arrival time, uwb_latency_ms = 0 in the testbed
    }
    EXPECT_EQ(a.stamp_ns, b.stamp_ns);  // one line / response, one arrival
  }

  // Health: the unknown address counted once per epoch.
  EXPECT_TRUE(pump_until([&] { return counters["published"] == per_epoch * kEpochs; }, step, 10s));
  EXPECT_EQ(counters["unknown_address"], static_cast<uint64_t>(kEpochs));
  EXPECT_EQ(counters["ranges"], 3u * kEpochs);
  if (tlv) {
    EXPECT_GE(counters["tlv_requests"], static_cast<uint64_t>(kEpochs));
    // auto reports the detected mode's counters (tlv here), so that they fit in ServiceHealth.
    EXPECT_EQ(counters.count("handshakes"), 0u);
  } else {
    EXPECT_EQ(counters["handshakes"], 1u);
    EXPECT_EQ(counters.count("tlv_requests"), 0u);
  }
  EXPECT_EQ(counters.count("clock_locked"), 1u);
  EXPECT_EQ(counters.count("clock_relocks"), 1u);
  uint64_t parse_errors = 0;
  for (const auto& [name, v] : counters) {
    if (name.rfind("parse_", 0) == 0) parse_errors += v;
  }
  if (pc.garbage) {
    EXPECT_GT(parse_errors, 0u);
  } else {
    EXPECT_EQ(parse_errors, 0u);
  }

  // SIGTERM: clean exit, the tag's stream stopped and back in TLV mode.
  ASSERT_EQ(::kill(gw.pid(), SIGTERM), 0);
  const auto status = gw.wait(10s);
  ASSERT_TRUE(status) << "the gateway did not exit on SIGTERM";
  EXPECT_TRUE(WIFEXITED(*status));
  EXPECT_EQ(WEXITSTATUS(*status), 0);
  EXPECT_TRUE(pump_until([&] { return !tag.in_shell(); }, [&] {
    tag.poll_input();
    std::this_thread::sleep_for(5ms);
  }));
  EXPECT_FALSE(tag.lec_streaming());
}

INSTANTIATE_TEST_SUITE_P(
    Modes, GatewayModes,
    ::testing::Values(ProcessCase{"tlv", "tlv", false, false}, ProcessCase{"shell", "lec", false, false},
                      ProcessCase{"auto", "tlv", false, false}, ProcessCase{"tlv", "tlv", true, false},
                      ProcessCase{"shell", "lec", true, false}, ProcessCase{"tlv", "tlv", false, true}),
    [](const ::testing::TestParamInfo<ProcessCase>& i) {
      return i.param.mode + (i.param.garbage ? "_garbage" : "") + (i.param.allow_unknown ? "_unknown" : "");
    });

TEST(GatewayProcess, RejectsBadOptionsWithAClearError) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{UAVLOC_GATEWAY_UWB_EXE, "--mode", "binary"},
        std::vector<std::string>{UAVLOC_GATEWAY_UWB_EXE, "--poll-hz", "0"},
        std::vector<std::string>{UAVLOC_GATEWAY_UWB_EXE, "--baud", "12345"},
        std::vector<std::string>{UAVLOC_GATEWAY_UWB_EXE, "--max-distance-m", "-1"}}) {
    Child c(args);
    ASSERT_GT(c.pid(), 0);
    const auto status = c.wait(10s);
    ASSERT_TRUE(status) << args[1];
    EXPECT_TRUE(WIFEXITED(*status));
    EXPECT_NE(WEXITSTATUS(*status), 0) << args[1] << " " << args[2];
  }
}

}  // namespace
}  // namespace uavloc::uwb
