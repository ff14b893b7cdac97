// uavloc-recorder: writes every sample of every uavloc topic to a .uavlog file (the format:
// uavloc/recording/format.hpp, idl/recording.proto).
//
// Each topic has a KEEP_ALL reader with the topic's QoS otherwise (reliable, transient-local): a
// recorder started late receives the writers' history first (the whole flight for DronePose and
// RangeSample, the latest value per instance for the state topics), and none of the samples that
// follow is overwritten before it is taken, as a keep-last-1 reader of a state topic would. Records
// are in the order they were taken. The file is flushed to the kernel every --flush-interval-s
// (0.5 s), so a SIGKILL loses at most that much; SIGTERM/SIGINT take what has arrived, then close
// (fsync). With --stop-after-done S the recorder stops by itself S seconds after MissionState says
// DONE, leaving the localizer time to publish its finals (localizer.final_grace_s, 1 s).
// Only samples of writers the access table allows are recorded (admission.hpp); every run's are,
// with their run ids, so a replay's consumers see what the live ones saw.
#include <google/protobuf/text_format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include "uavloc/runtime/cli_checks.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <memory>
#include <optional>
#include <type_traits>

#include "uavloc/recording/format.hpp"
#include "uavloc/recording/samples.hpp"
#include "uavloc/runtime/admission.hpp"
#include "uavloc/runtime/service.hpp"

namespace {

using namespace uavloc;
namespace rec = uavloc::recording;
using steady = std::chrono::steady_clock;
constexpr const char* kKind = "recorder";

struct Options {
  std::string output;  // empty: uavloc-<UTC start>.uavlog
  std::vector<std::string> topics;
  bool overwrite = false;
  std::optional<double> stop_after_done_s;
  double flush_interval_s = 0.5;
};

class Channel {
 public:
  virtual ~Channel() = default;
  virtual size_t drain() = 0;
  virtual dds_entity_t condition() const = 0;
};

// One topic's reader and its records.
template <class T>
class TopicRecorder final : public Channel {
 public:
  using OnSample = std::function<void(const T&)>;

  TopicRecorder(Service& svc, rec::Writer& writer, std::atomic<uint64_t>& total, OnSample on_sample)
      : topic_(dds::make_topic<T>(svc.participant())),
        reader_(svc.participant(), topic_, &reader_qos()),
        rc_(reader_.handle()),
        check_(reader_.handle(), dds::TopicTraits<T>::name(), svc.health()),
        writer_(writer),
        count_(svc.health().counter(std::string("records_") + dds::TopicTraits<T>::name())),
        total_(total),
        on_sample_(std::move(on_sample)) {}

  size_t drain() override {
    return reader_.take(
        [&](const dds::Sample<T>& s) {
          if (!s.info.valid_data) return;  // instance state changes only (a writer went away)
          if (!check_.allowed(s.info)) return;  // a writer the access table does not allow
          record_.Clear();
          record_.set_topic(dds::TopicTraits<T>::name());
          record_.set_receive_ns(SystemClock::instance().now_ns());
          if (s.info.source_timestamp != DDS_TIME_INVALID)
            record_.set_source_ns(s.info.source_timestamp);
          rec::to_proto(s.data, *rec::Mirror<T>::mutable_get(record_));
          writer_.write(record_);
          ++count_;
          ++total_;
          if (on_sample_) on_sample_(s.data);
        },
        rc_.handle());
  }
  dds_entity_t condition() const override { return rc_.handle(); }

 private:
  static const dds::Qos& reader_qos() {
    static const dds::Qos q = [] {
      dds::Qos x = dds::TopicTraits<T>::qos();
      dds_qset_history(x.get(), DDS_HISTORY_KEEP_ALL, 0);
      dds_qset_resource_limits(x.get(), DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                               DDS_LENGTH_UNLIMITED);
      return x;
    }();
    return q;
  }

  dds::Topic<T> topic_;
  dds::Reader<T> reader_;
  dds::ReadCondition rc_;
  WriterCheck check_;
  rec::Writer& writer_;
  std::atomic<uint64_t>& count_;
  std::atomic<uint64_t>& total_;
  OnSample on_sample_;
  rec::Record record_;
};

std::string default_output(int64_t now_ns) {
  const std::time_t t = static_cast<std::time_t>(now_ns / kNsPerSec);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "uavloc-%Y%m%dT%H%M%SZ.uavlog", &tm);
  return buf;
}

int run(const CommonOptions& common, Options opt, ShutdownSignal& shutdown, int argc, char** argv) {
  setup_logging(common.log_level, kKind);
  const auto cfg = config::load(common.config_path);
  if (opt.topics.empty()) opt.topics = rec::all_topics();
  const auto selected = [&](std::string_view name) {
    return std::find(opt.topics.begin(), opt.topics.end(), name) != opt.topics.end();
  };
  if (opt.stop_after_done_s && !selected("MissionState"))
    throw std::invalid_argument("--stop-after-done needs the MissionState topic (see --topics)");

  Service svc(kKind, common, cfg, shutdown);
  const int64_t start_ns = SystemClock::instance().now_ns();
  if (opt.output.empty()) opt.output = default_output(start_ns);

  rec::Header header;
  header.set_uavloc_version(UAVLOC_VERSION);
  header.set_start_ns(start_ns);
  char host[256] = "";
  gethostname(host, sizeof host - 1);
  header.set_hostname(host);
  for (int i = 0; i < argc; ++i) header.add_command_line(argv[i]);
  std::string config_text;
  google::protobuf::TextFormat::PrintToString(cfg, &config_text);
  header.set_station_config(config_text);
  header.set_config_origin(common.config_path.empty() ? std::string(config::kEmbeddedName)
                                                      : common.config_path);
  header.set_dds_domain(
      static_cast<uint32_t>(common.domain >= 0 ? common.domain : cfg.dds().domain_id()));
  for (const auto& t : opt.topics) header.add_topics(t);
  header.set_service_id(svc.id());
  rec::Writer writer(opt.output, header, opt.overwrite);

  auto& health = svc.health();
  auto& c_records = health.counter("records");
  auto& c_bytes = health.counter("bytes");
  std::optional<steady::time_point> done_at;
  std::vector<std::unique_ptr<Channel>> channels;
  rec::for_each_topic_type([&](auto* tag) {
    using T = std::remove_pointer_t<decltype(tag)>;
    if (!selected(dds::TopicTraits<T>::name())) return;
    typename TopicRecorder<T>::OnSample on_sample;
    if constexpr (std::is_same_v<T, uavloc_MissionState>) {
      on_sample = [&](const uavloc_MissionState& m) {
        if (m.phase != uavloc_PHASE_DONE || done_at) return;
        done_at = steady::now();
        if (opt.stop_after_done_s)
          spdlog::info("mission '{}' done: stopping in {:.1f} s", m.mission_id,
                       *opt.stop_after_done_s);
      };
    }
    auto c = std::make_unique<TopicRecorder<T>>(svc, writer, c_records, std::move(on_sample));
    svc.on_readable(c->condition(), [p = c.get()] { p->drain(); });
    channels.push_back(std::move(c));
  });

  const auto flush_period =
      std::chrono::milliseconds(std::max<int64_t>(10, std::llround(opt.flush_interval_s * 1e3)));
  svc.every(flush_period, [&] {
    writer.flush();
    c_bytes = writer.bytes();
  });
  if (opt.stop_after_done_s) {
    svc.every(std::chrono::milliseconds(100), [&] {
      if (done_at &&
          steady::now() >= *done_at + std::chrono::duration_cast<steady::duration>(
                                          std::chrono::duration<double>(*opt.stop_after_done_s))) {
        spdlog::info("{:.1f} s after the mission's end: stopping", *opt.stop_after_done_s);
        svc.stop();
      }
    });
  }

  std::string names;
  for (const auto& t : opt.topics) names += (names.empty() ? "" : ",") + t;
  spdlog::info("recording {} to {}", names, opt.output);
  const int rc = svc.run();
  for (auto& c : channels) c->drain();  // what arrived since the loop last woke up
  writer.close();
  c_bytes = writer.bytes();
  std::string per_topic;
  for (const auto& [k, v] : health.snapshot())
    if (k.rfind("records_", 0) == 0)
      per_topic += fmt::format("{}{} {}", per_topic.empty() ? "" : ", ", v, k.substr(8));
  spdlog::info("wrote {} records ({}), {} bytes, to {}", writer.records(), per_topic,
               writer.bytes(), opt.output);
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  ShutdownSignal shutdown;  // first: blocks SIGINT/SIGTERM in every thread
  CLI::App app{
      "uavloc-recorder: records every sample of the uavloc topics (DronePose, RangeSample, "
      "GroundTruth, "
      "DroneTruth, MissionState, PositionEstimate, ServiceHealth) to a .uavlog file, for "
      "uavloc-replay and offline analysis.\n"
      "Late joining is fine: the transient-local history (the whole flight for poses and ranges) "
      "is recorded first. The file is flushed every --flush-interval-s, so a crash loses at most "
      "that much and the file stays readable up to its last complete record; SIGTERM/SIGINT close "
      "it cleanly. ServiceHealth counters: records, records_<Topic>, bytes.\n"
      "Inspect a recording with: uavloc-replay --info FILE"};
  CommonOptions common;
  add_common_options(app, common);
  Options opt;
  app.add_option("-o,--output", opt.output,
                 "Output file (default: uavloc-<UTC start time>.uavlog in the current directory)");
  app.add_flag("--overwrite", opt.overwrite,
               "Replace the output file if it exists (default: refuse)");
  app.add_option("--topics", opt.topics, "Topics to record, comma separated (default: all)")
      ->delimiter(',')
      ->check(CLI::IsMember(uavloc::recording::all_topics()));
  app.add_option(
         "--stop-after-done", opt.stop_after_done_s,
         "Stop S seconds after MissionState reaches DONE (the localizer publishes its finals "
         "localizer.final_grace_s after DONE): a scripted mission's recording ends by itself")
      ->check(uavloc::cli::non_negative());
  app.add_option("--flush-interval-s", opt.flush_interval_s,
                 "Hand buffered records to the kernel this often: what a crash (SIGKILL) can lose")
      ->check(uavloc::cli::range(0.01, 10))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  return run_main(kKind, [&] { return run(common, opt, shutdown, argc, argv); });
}
