#include "uavloc/runtime/admission.hpp"

#include <spdlog/spdlog.h>

#include <cstdlib>
#include <random>
#include <stdexcept>

namespace uavloc {

// --- run ids ----------------------------------------------------------------------------------

uint64_t new_run_id() {
  std::random_device rd;
  uint64_t r = 0;
  while (r == 0) r = (static_cast<uint64_t>(rd()) << 32) ^ rd() ^ static_cast<uint64_t>(SystemClock::instance().now_ns());
  return r;
}

std::string format_run_id(uint64_t run) { return fmt::format("{:016x}", run); }

std::optional<uint64_t> parse_run_id(std::string_view s) {
  if (s.empty() || s.size() > 16) return std::nullopt;
  uint64_t v = 0;
  for (const char c : s) {
    int d;
    if (c >= '0' && c <= '9') d = c - '0';
    else if (c >= 'a' && c <= 'f') d = c - 'a' + 10;
    else if (c >= 'A' && c <= 'F') d = c - 'A' + 10;
    else return std::nullopt;
    v = v << 4 | static_cast<uint64_t>(d);
  }
  if (v == 0) return std::nullopt;
  return v;
}

std::optional<uint64_t> configured_run_id(const CommonOptions& common) {
  std::string text = common.run_id;
  const char* from = "--run-id";
  if (text.empty()) {
    const char* env = std::getenv("UAVLOC_RUN_ID");
    if (!env || !*env) return std::nullopt;
    text = env;
    from = "UAVLOC_RUN_ID";
  }
  const auto r = parse_run_id(text);
  if (!r) throw std::invalid_argument(std::string(from) + " '" + text + "' is not a run id (1 to 16 hex digits, not 0)");
  return r;
}

// --- WriterCheck ------------------------------------------------------------------------------

namespace {

// One lookup of the matched publication: its declared identity, and its GUID for messages when it
// declared none.
struct Described {
  std::optional<access::Identity> id;
  std::string guid;
};
Described describe(dds_entity_t reader, dds_instance_handle_t publication) {
  dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader, publication);
  if (!ep) return {std::nullopt, "an unmatched writer"};
  Described d;
  void* ud = nullptr;
  size_t n = 0;
  if (ep->qos && dds_qget_userdata(ep->qos, &ud, &n) && ud && n > 0)
    d.id = access::decode(std::string_view(static_cast<const char*>(ud), n));
  dds_free(ud);
  if (!d.id) {
    d.guid = "writer ";
    for (size_t i = 0; i < sizeof ep->key.v; ++i) d.guid += fmt::format("{:02x}", ep->key.v[i]);
  }
  dds_builtintopic_free_endpoint(ep);
  return d;
}

}  // namespace

WriterCheck::WriterCheck(dds_entity_t reader, std::string topic, Health& health, const access::Table& table)
    : reader_(reader),
      topic_(std::move(topic)),
      table_(table),
      counter_(health.counter("foreign_" + topic_)) {
  // Resolve each writer when it matches, before its data: a writer that publishes and leaves at
  // once (a replay's last MissionState) is gone by the time its samples are taken.
  dds_listener_t* l = dds_create_listener(this);
  dds_lset_subscription_matched(l, [](dds_entity_t rd, const dds_subscription_matched_status_t st, void* arg) {
    if (st.current_count_change > 0) static_cast<WriterCheck*>(arg)->resolve(rd, st.last_publication_handle);
  });
  dds_set_listener(reader_, l);
  dds_delete_listener(l);
  dds_instance_handle_t hs[256];
  const dds_return_t n = dds_get_matched_publications(reader_, hs, 256);
  for (dds_return_t i = 0; i < std::min<dds_return_t>(n, 256); ++i) resolve(reader_, hs[i]);
}

WriterCheck::~WriterCheck() { (void)dds_set_listener(reader_, nullptr); }

void WriterCheck::resolve(dds_entity_t reader, dds_instance_handle_t publication) {
  Described d = describe(reader, publication);
  std::lock_guard lock(mu_);
  writers_.try_emplace(publication, Writer{std::move(d.id), std::move(d.guid)});
}

std::optional<access::Identity> WriterCheck::identity(dds_instance_handle_t publication) {
  {
    std::lock_guard lock(mu_);
    if (const auto it = writers_.find(publication); it != writers_.end()) return it->second.id;
  }
  resolve(reader_, publication);
  std::lock_guard lock(mu_);
  return writers_.at(publication).id;
}

bool WriterCheck::allowed(const dds_sample_info_t& info) {
  auto it = verdicts_.find(info.publication_handle);
  if (it == verdicts_.end()) {
    const auto id = identity(info.publication_handle);
    const bool ok = id && table_.may_publish(id->kind, topic_);
    if (!ok) {
      std::string who;
      if (id) {
        who = fmt::format("'{}' (kind {})", id->service_id, id->kind);
      } else {
        std::lock_guard lock(mu_);
        who = writers_.at(info.publication_handle).guid + " with no uavloc identity";
      }
      spdlog::warn("refusing {} from {}: only {} may publish it (counted in foreign_{}; logged once per writer)",
                   topic_, who, table_.publishers_of(topic_), topic_);
    }
    it = verdicts_.emplace(info.publication_handle, ok).first;
  }
  if (!it->second) ++counter_;
  return it->second;
}

// --- RunScope ---------------------------------------------------------------------------------

RunScope::RunScope(Health& health, std::string mission_id, std::optional<uint64_t> fixed)
    : health_(health), mission_id_(std::move(mission_id)) {
  if (fixed) {
    known_ = true;
    run_ = *fixed;
    spdlog::debug("admitting mission run {} only", format_run_id(run_));
  }
}

bool RunScope::accept_mission(const uavloc_MissionState& m) {
  if (mission_id_ != m.mission_id) {
    ++health_.counter("other_mission");
    if (warned_missions_.insert(m.mission_id).second)
      spdlog::warn("ignoring MissionState of mission '{}' (the config's is '{}')", m.mission_id, mission_id_);
    return false;
  }
  if (!known_) {
    known_ = true;
    run_ = m.run_id;
    spdlog::info("mission '{}' run {}", mission_id_, format_run_id(run_));
  }
  return accept(m.run_id, "MissionState");
}

bool RunScope::accept(uint64_t run, const char* topic) {
  if (run == run_) return true;
  ++health_.counter(std::string("other_run_") + topic);
  if (warned_runs_.insert(run).second)
    spdlog::warn("ignoring samples of run {} (this service works for run {} of mission '{}'): first a {}; "
                 "counted in other_run_<topic>, logged once per run",
                 format_run_id(run), format_run_id(run_), mission_id_, topic);
  return false;
}

// --- RunFollower ------------------------------------------------------------------------------

RunFollower::RunFollower(const dds::Participant& p, Health& health, std::string mission_id,
                         std::optional<uint64_t> fixed)
    : health_(health),
      mission_id_(std::move(mission_id)),
      fixed_(fixed.has_value()),
      sub_(p),
      rc_(sub_.reader.handle()),
      check_(sub_.reader.handle(), "MissionState", health) {
  if (fixed) {
    run_ = *fixed;
    known_ = true;
    spdlog::info("stamping mission run {} (fixed by --run-id / UAVLOC_RUN_ID)", format_run_id(*fixed));
  }
}

bool RunFollower::writer_alive(dds_instance_handle_t h) const {
  dds_instance_handle_t hs[64];
  const dds_return_t n = dds_get_matched_publications(sub_.reader.handle(), hs, 64);
  for (dds_return_t i = 0; i < std::min<dds_return_t>(n, 64); ++i)
    if (hs[i] == h) return true;
  return false;
}

void RunFollower::poll() {
  sub_.reader.take(
      [&](const dds::Sample<uavloc_MissionState>& s) {
        if (!s.info.valid_data || fixed_) return;
        if (mission_id_ != s.data.mission_id) return;
        if (!check_.allowed(s.info)) return;
        const uint64_t run = s.data.run_id;
        if (known_ && run == run_) {
          run_writer_ = s.info.publication_handle;
          run_done_ = s.data.phase == uavloc_PHASE_DONE;
          return;
        }
        // A new run replaces the current one only once that is over: DONE, or its survey gone.
        if (known_ && !run_done_ && writer_alive(run_writer_)) {
          ++health_.counter("other_run_MissionState");
          spdlog::warn("ignoring run {} of mission '{}': run {} is still in progress", format_run_id(run),
                       mission_id_, format_run_id(run_.load()));
          return;
        }
        if (known_)
          spdlog::info("mission '{}': run {} follows run {}", mission_id_, format_run_id(run),
                       format_run_id(run_.load()));
        else
          spdlog::info("mission '{}' run {}", mission_id_, format_run_id(run));
        run_ = run;
        known_ = true;
        run_writer_ = s.info.publication_handle;
        run_done_ = s.data.phase == uavloc_PHASE_DONE;
      },
      rc_.handle());
}

void warn_no_run(const char* topic, std::chrono::nanoseconds hold) {
  spdlog::warn("no MissionState named the mission run within {:.0f} s: publishing {} with run 0 (only "
               "services of run 0 accept them; start uavloc-survey, or give --run-id)",
               std::chrono::duration<double>(hold).count(), topic);
}

}  // namespace uavloc
