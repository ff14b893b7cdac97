// uavloc-replay: republishes a .uavlog recording (uavloc-recorder) on the uavloc topics, each with
// its normal QoS, at the recorded pace scaled by --speed or as fast as DDS flow control allows
// (--fast); --info prints what a recording holds without touching DDS.
//
// Ordering: records are published in file order (the order the recorder took them), one writer per
// topic. DDS orders samples per writer only, so before each MissionState record the replay waits
// until every reader has acknowledged everything the other writers published (dds_wait_for_acks):
// a localizer sees MissionState DONE only after the poses and ranges that preceded it, and its
// finals (localizer.final_grace_s later) use the whole flight even in --fast mode. The same wait
// happens at the end, before --linger or exit, so nothing is lost when the writers go away.
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "uavloc/runtime/cli_checks.hpp"

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <type_traits>

#include "uavloc/recording/format.hpp"
#include "uavloc/recording/samples.hpp"
#include "uavloc/recording/summary.hpp"
#include "uavloc/runtime/service.hpp"

namespace {

using namespace uavloc;
namespace rec = uavloc::recording;
using steady = std::chrono::steady_clock;
constexpr const char* kKind = "replay";

struct Options {
  std::string file;
  bool info = false;
  bool json = false;
  double speed = 1;
  bool fast = false;
  std::vector<std::string> topics;
  std::vector<std::string> exclude;
  double linger_s = 0;
  uint32_t wait_readers = 0;
  double wait_timeout_s = 30;
  double progress_s = 5;
};

constexpr dds_duration_t kAckTimeout = DDS_SECS(30);

class Player {
 public:
  virtual ~Player() = default;
  virtual void publish(const rec::Record& r) = 0;
  virtual dds_entity_t writer() const = 0;
  virtual bool wait_for_readers(uint32_t n, std::chrono::nanoseconds timeout) const = 0;
  virtual const char* name() const = 0;
};

template <class T>
class TopicPlayer final : public Player {
 public:
  explicit TopicPlayer(const dds::Participant& p) : pub_(p) {}
  void publish(const rec::Record& r) override {
    T s;
    if constexpr (std::is_same_v<T, uavloc_ServiceHealth>) {
      rec::from_proto(rec::Mirror<T>::get(r), s, counters_);
    } else {
      rec::from_proto(rec::Mirror<T>::get(r), s);
    }
    pub_.writer.write(s);
  }
  dds_entity_t writer() const override { return pub_.writer.handle(); }
  bool wait_for_readers(uint32_t n, std::chrono::nanoseconds timeout) const override {
    return pub_.writer.wait_for_readers(n, timeout);
  }
  const char* name() const override { return dds::TopicTraits<T>::name(); }

 private:
  dds::Publication<T> pub_;
  std::vector<uavloc_Counter> counters_;
};

// Waits until every reader acknowledged what `players` (except `skip`) published.
void wait_for_acks(const std::vector<std::unique_ptr<Player>>& players, const Player* skip) {
  for (const auto& p : players) {
    if (p.get() == skip) continue;
    const dds_return_t rc = dds_wait_for_acks(p->writer(), kAckTimeout);
    if (rc == DDS_RETCODE_TIMEOUT) {
      spdlog::warn("{}: readers did not acknowledge within 30 s; going on", p->name());
    } else {
      dds::check(rc, "dds_wait_for_acks");
    }
  }
}

int info(const Options& opt) {
  rec::Reader reader(opt.file);
  const auto s = rec::summarize(reader);
  std::cout << (opt.json ? rec::to_json(s) : rec::to_text(s));
  if (s.truncated) std::fprintf(stderr, "uavloc-replay: warning: %s\n", s.warning.c_str());
  return EXIT_SUCCESS;
}

int replay(const CommonOptions& common, Options opt, ShutdownSignal& shutdown) {
  setup_logging(common.log_level, kKind);
  rec::Reader reader(opt.file);  // a bad file fails before any DDS
  if (opt.topics.empty()) opt.topics = rec::all_topics();
  std::set<std::string> selected(opt.topics.begin(), opt.topics.end());
  for (const auto& t : opt.exclude) selected.erase(t);
  if (selected.empty()) throw std::invalid_argument("--topics/--exclude leave no topic to replay");

  const auto cfg = config::load(common.config_path);
  Service svc(kKind, common, cfg, shutdown);
  auto& health = svc.health();
  auto& c_records = health.counter("records");
  auto& c_skipped = health.counter("skipped");
  std::vector<std::unique_ptr<Player>> players;
  std::map<rec::Record::SampleCase, std::pair<Player*, std::atomic<uint64_t>*>> by_case;
  rec::for_each_topic_type([&](auto* tag) {
    using T = std::remove_pointer_t<decltype(tag)>;
    if (!selected.count(dds::TopicTraits<T>::name())) return;
    players.push_back(std::make_unique<TopicPlayer<T>>(svc.participant()));
    by_case[rec::Mirror<T>::kCase] = {
        players.back().get(),
        &health.counter(std::string("records_") + dds::TopicTraits<T>::name())};
  });
  health.set_state(uavloc_SERVICE_RUNNING);
  svc.publish_health();

  if (opt.wait_readers > 0) {
    const auto deadline = steady::now() + std::chrono::duration_cast<steady::duration>(
                                              std::chrono::duration<double>(opt.wait_timeout_s));
    std::string missing;
    for (const auto& p : players)
      if (!p->wait_for_readers(opt.wait_readers,
                               std::max(steady::duration::zero(), deadline - steady::now())))
        missing += std::string(missing.empty() ? "" : ", ") + p->name();
    if (!missing.empty())
      spdlog::warn(
          "fewer than {} readers after {:.0f} s on {}; replaying anyway (late readers get the "
          "transient-local history)",
          opt.wait_readers, opt.wait_timeout_s, missing);
  }

  std::string names;
  for (const auto& t : selected) names += (names.empty() ? "" : ",") + t;
  spdlog::info("replaying {} ({} bytes, recorded on {} at {}) {}: {}", opt.file, reader.size(),
               reader.header().hostname(), reader.header().start_ns(),
               opt.fast ? "as fast as possible" : fmt::format("at x{}", opt.speed), names);

  const auto t0 = steady::now();
  auto next_progress = t0 + std::chrono::duration_cast<steady::duration>(
                                std::chrono::duration<double>(opt.progress_s));
  auto next_health = t0 + std::chrono::seconds(1);
  std::optional<int64_t> first_ns;
  int64_t last_ns = 0;
  rec::Record r;
  while (!shutdown.requested() && reader.next(r)) {
    const auto it = by_case.find(r.sample_case());
    if (it == by_case.end()) {
      ++c_skipped;
      continue;
    }
    if (!first_ns) first_ns = r.receive_ns();
    last_ns = std::max(last_ns, r.receive_ns());
    if (!opt.fast) {
      const double dt_s = static_cast<double>(r.receive_ns() - *first_ns) * 1e-9 / opt.speed;
      const auto due =
          t0 + std::chrono::duration_cast<steady::duration>(std::chrono::duration<double>(dt_s));
      if (due > steady::now() && shutdown.wait_for(due - steady::now())) break;
    }
    auto [player, counter] = it->second;
    if (r.sample_case() == rec::Record::kMissionState) wait_for_acks(players, player);
    player->publish(r);
    ++*counter;
    ++c_records;
    const auto now = steady::now();
    if (now >= next_health) {
      svc.publish_health();
      next_health = now + std::chrono::seconds(1);
    }
    if (opt.progress_s > 0 && now >= next_progress) {
      const double el = std::chrono::duration<double>(now - t0).count();
      spdlog::info(
          "{:3.0f}% of the file, {} records in {:.1f} s ({:.0f}/s), recording time +{:.1f} s",
          100.0 * static_cast<double>(reader.offset()) / static_cast<double>(reader.size()),
          c_records.load(), el, static_cast<double>(c_records.load()) / el,
          static_cast<double>(r.receive_ns() - *first_ns) * 1e-9);
      next_progress = now + std::chrono::duration_cast<steady::duration>(
                                std::chrono::duration<double>(opt.progress_s));
    }
  }
  const bool interrupted = shutdown.requested();
  if (!interrupted) wait_for_acks(players, nullptr);
  const double el = std::chrono::duration<double>(steady::now() - t0).count();
  std::string per_topic;
  for (const auto& [k, v] : health.snapshot())
    if (k.rfind("records_", 0) == 0)
      per_topic += fmt::format("{}{} {}", per_topic.empty() ? "" : ", ", v, k.substr(8));
  spdlog::info("{} {} records ({}) of {:.1f} s recorded in {:.2f} s ({:.0f} records/s); {} skipped",
               interrupted ? "interrupted after" : "replayed", c_records.load(), per_topic,
               first_ns ? static_cast<double>(last_ns - *first_ns) * 1e-9 : 0.0, el,
               el > 0 ? static_cast<double>(c_records.load()) / el : 0.0, c_skipped.load());
  if (reader.truncated()) spdlog::warn("{}", reader.warning());
  svc.publish_health();
  if (!interrupted && opt.linger_s > 0) {
    spdlog::info("keeping the writers for {:.1f} s (late readers get the transient-local history)",
                 opt.linger_s);
    shutdown.wait_for(std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::duration<double>(opt.linger_s)));
  }
  health.set_state(uavloc_SERVICE_STOPPING);
  return EXIT_SUCCESS;
}

}  // namespace

int main(int argc, char** argv) {
  ShutdownSignal shutdown;  // first: blocks SIGINT/SIGTERM in every thread
  CLI::App app{
      "uavloc-replay: republishes a .uavlog recording (uavloc-recorder) on the uavloc topics with "
      "their normal QoS, at the recorded pace (--speed X) or as fast as possible (--fast), then "
      "exits.\n"
      "To re-run the localizer on a recorded flight, start uavloc-localizer (and a dashboard) on a "
      "fresh --domain and replay there without the live results:\n"
      "  uavloc-replay FILE --domain 5 --fast --exclude PositionEstimate,ServiceHealth,DroneTruth "
      "--wait-readers 1\n"
      "(DroneTruth: nothing but the recorder reads it, and --wait-readers waits for a reader on "
      "every "
      "replayed topic.)\n"
      "--info prints a summary (duration, records per topic, drones, GDs, services) without DDS."};
  CommonOptions common;
  add_common_options(app, common);
  Options opt;
  app.add_option("file", opt.file, "The .uavlog file")->required()->check(CLI::ExistingFile);
  auto* info_flag =
      app.add_flag("--info", opt.info, "Print what the recording holds and exit (no DDS)");
  app.add_flag("--json", opt.json, "With --info: one JSON object on stdout, for scripts")
      ->needs(info_flag);
  auto* speed = app.add_option("--speed", opt.speed, "Pace: recorded time / X (2 = twice as fast)")
                    ->check(uavloc::cli::positive())
                    ->capture_default_str();
  app.add_flag("--fast", opt.fast, "As fast as DDS flow control allows (ignores the recorded pace)")
      ->excludes(speed);
  app.add_option("--topics", opt.topics,
                 "Topics to replay, comma separated (default: all in the file)")
      ->delimiter(',')
      ->check(CLI::IsMember(rec::all_topics()));
  app.add_option(
         "--exclude", opt.exclude,
         "Topics not to replay, e.g. PositionEstimate,ServiceHealth so that a fresh localizer "
         "recomputes the estimates")
      ->delimiter(',')
      ->check(CLI::IsMember(rec::all_topics()));
  app.add_option(
         "--wait-readers", opt.wait_readers,
         "Before the first record, wait until every replayed topic has N matched readers (at "
         "most --wait-timeout seconds, then go on with a warning): exclude topics nobody reads")
      ->capture_default_str();
  app.add_option("--wait-timeout", opt.wait_timeout_s, "Seconds --wait-readers waits at most")
      ->check(uavloc::cli::non_negative())
      ->capture_default_str();
  app.add_option("--linger", opt.linger_s,
                 "After the last record keep the writers S seconds, so that late readers still get "
                 "the transient-local history")
      ->check(uavloc::cli::non_negative())
      ->capture_default_str();
  app.add_option("--progress-interval", opt.progress_s,
                 "Seconds between progress lines on stderr (0: none)")
      ->check(uavloc::cli::non_negative())
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (opt.info) {
    return run_main(kKind, [&] { return info(opt); });
  }
  return run_main(kKind, [&] { return replay(common, opt, shutdown); });
}
