// The real uavloc-gateway-uwb executable against the simulated tag, read back over DDS
// (loopback, CYCLONEDDS_URI from ctest): handshake, RangeSample content, health counters, and a
// clean SIGTERM that leaves the tag in TLV mode.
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

TEST(GatewayProcess, PublishesRangeSamplesFromTheSimulatedTagAndStopsCleanly) {
  const int domain = 40 + static_cast<int>(getpid() % 10);
  sim::ShellTag tag(testing::temp_link("gateway"));
  dds::Participant participant(static_cast<dds_domainid_t>(domain));
  dds::Subscription<uavloc_RangeSample> ranges(participant);
  dds::Subscription<uavloc_ServiceHealth> health(participant);

  // A drone id and service id of our own: other processes on the domain cannot mix in.
  const std::string drone = "uwb-test-drone-" + std::to_string(getpid());
  const std::string service = "uwb-test-" + std::to_string(getpid());
  Child gw({UAVLOC_GATEWAY_UWB_EXE, "--device", tag.link_path(), "--domain", std::to_string(domain),
            "--service-id", service, "--drone", drone});
  ASSERT_GT(gw.pid(), 0);

  // Per epoch: GD1 (0x1A01), an address no GD has, GD5 (0x1A05) -- the default testbed config.
  const auto epoch = [](int k) {
    return std::vector<sim::AnchorRange>{{0x1A01, 10.0 + k * 0.25}, {0x7777, 3.0}, {0x1A05, 40.0 - k * 0.5}};
  };
  constexpr int kEpochs = 20;
  int sent = 0;
  std::map<uint32_t, uavloc_RangeSample> by_seq;
  std::map<std::string, uint64_t> counters;
  const int64_t t0 = SystemClock::instance().now_ns();
  const auto step = [&] {
    tag.poll_input();
    if (tag.streaming() && sent < kEpochs) tag.emit_epoch(epoch(sent++));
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
    std::this_thread::sleep_for(10ms);
  };
  ASSERT_TRUE(pump_until([&] { return by_seq.size() >= 2u * kEpochs; }, step, 30s))
      << "got " << by_seq.size() << " samples, sent " << sent << " epochs";
  ASSERT_EQ(by_seq.size(), 2u * kEpochs);
  for (int k = 0; k < kEpochs; ++k) {
    SCOPED_TRACE(k);
    const auto& a = by_seq.at(static_cast<uint32_t>(2 * k));
    const auto& b = by_seq.at(static_cast<uint32_t>(2 * k + 1));
    EXPECT_EQ(a.drone_id, drone);
    EXPECT_STREQ(a.gd_id, "GD1");
    EXPECT_EQ(a.uwb_address, 0x1A01);
    EXPECT_NEAR(a.slant_m, 10.0 + k * 0.25, 1e-9);
    EXPECT_STREQ(b.gd_id, "GD5");
    EXPECT_NEAR(b.slant_m, 40.0 - k * 0.5, 1e-9);
    for (const auto* s : {&a, &b}) {
      EXPECT_EQ(s->quality, 100);
      EXPECT_STREQ(s->source, "lec");
      EXPECT_GE(s->stamp_ns, t0);  // arrival time, uwb_latency_ms = 0 in the testbed
    }
    EXPECT_EQ(a.stamp_ns, b.stamp_ns);  // one line, one arrival
  }

  // Health: the unknown address counted once per epoch, nothing else wrong.
  EXPECT_TRUE(pump_until([&] { return counters["published"] == 2u * kEpochs; }, step, 10s));
  EXPECT_EQ(counters["unknown_address"], static_cast<uint64_t>(kEpochs));
  EXPECT_EQ(counters["ranges"], 3u * kEpochs);
  EXPECT_EQ(counters["handshakes"], 1u);
  EXPECT_EQ(counters["parse_truncated"], 0u);
  EXPECT_EQ(counters["parse_not_a_record"], 0u);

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
  EXPECT_FALSE(tag.streaming());
}

TEST(GatewayProcess, RejectsBadOptionsWithAClearError) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{UAVLOC_GATEWAY_UWB_EXE, "--mode", "tlv"},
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
