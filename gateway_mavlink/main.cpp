// uavloc-gateway-mavlink: the drone's autopilot (MAVLink) -> DronePose.
//
// Acts as a ground station on the link: sends its own HEARTBEAT at 1 Hz and asks the autopilot for
// the streams it needs (SET_MESSAGE_INTERVAL), because real autopilots stream nothing useful until
// asked. Poses are converted to ENU about HOME (the config's, or the autopilot's HOME_POSITION when
// drone.home_from_autopilot) and stamped with the autopilot's measurement time mapped onto the
// station clock (TIMESYNC at 1 Hz, SYSTEM_TIME, arrival bound: time_map.hpp).
// With a signing key (--signing-key / drone.mavlink_signing_key_file) incoming signed frames are
// verified (MAVLink 2 signing: signing.hpp), unsigned ones accepted and counted or, with
// --require-signing, rejected; everything the gateway sends is signed with its own link id.
// The ground-station behaviour is the library's (ground_station.hpp: unit-tested with a fake link
// and clock); this file wires it to the link, the clocks, DDS and the log.
// Threads: the I/O thread owns the link and the ground station; the service loop only publishes
// health (thread-safe counters).
#include <CLI/CLI.hpp>

#include "uavloc/runtime/cli_checks.hpp"
#include <spdlog/spdlog.h>

#include <array>
#include <memory>
#include <thread>

#include "uavloc/mavlink/ground_station.hpp"
#include "uavloc/mavlink/transport.hpp"
#include "uavloc/mavlink/url.hpp"
#include "uavloc/runtime/admission.hpp"
#include "uavloc/runtime/service.hpp"

namespace {

using namespace uavloc;

struct Options {
  CommonOptions common;
  std::string url;
  std::string drone;
  int sysid = -1;
  double heartbeat_timeout_s = -1;  // -1: the config's drone.heartbeat_timeout_s
  bool home_from_autopilot = false;
  std::string signing_key_file;  // empty: the config's drone.mavlink_signing_key_file
  bool require_signing = false;  // or the config's drone.mavlink_require_signing
  int signing_link_id = 0;
};

// The link's signing state, or none without a key.
std::shared_ptr<mav::Signing> make_signing(const Options& o, const config::Drone& drone) {
  const std::string file = o.signing_key_file.empty() ? drone.mavlink_signing_key_file() : o.signing_key_file;
  const bool require = o.require_signing || drone.mavlink_require_signing();
  if (file.empty()) {
    if (require) throw std::invalid_argument("--require-signing needs a key (--signing-key FILE)");
    return nullptr;
  }
  auto s = std::make_shared<mav::Signing>(mav::load_signing_key(file), static_cast<uint8_t>(o.signing_link_id),
                                          require, SystemClock::instance().now_ns());
  spdlog::info("MAVLink signing: key from {}, our link id {}; unsigned frames {}", file, o.signing_link_id,
               require ? "rejected" : "accepted (counted: unsigned_accepted)");
  return s;
}

class Gateway : public mav::GroundStationListener {
 public:
  Gateway(Service& svc, const Options& o, const config::Drone& drone)
      : svc_(svc),
        endpoint_(mav::parse_url(o.url.empty() ? drone.mavlink_url() : o.url)),
        drone_id_(o.drone.empty() ? drone.id() : o.drone),
        heartbeat_timeout_s_(o.heartbeat_timeout_s > 0 ? o.heartbeat_timeout_s : drone.heartbeat_timeout_s()),
        home_from_autopilot_(o.home_from_autopilot || drone.home_from_autopilot()),
        run_(svc.participant(), svc.health(), svc.config().mission().mission_id(), configured_run_id(o.common)),
        poses_(svc.participant(), run_) {
    if (!(heartbeat_timeout_s_ > 0)) {
      throw std::invalid_argument("drone.heartbeat_timeout_s must be > 0 (got " +
                                  std::to_string(heartbeat_timeout_s_) + ")");
    }
    svc.on_readable(run_.condition(), [this] {
      run_.poll();
      poses_.flush();
    });
    svc.every(std::chrono::milliseconds(200), [this] { poses_.flush(); });
    link_ = mav::open_transport(endpoint_);
    mav::GroundStation::Params gp;
    gp.tracker = mav::PoseTracker::Params{
        static_cast<uint8_t>(o.sysid >= 0 ? o.sysid : static_cast<int>(drone.sysid())),
        static_cast<int64_t>(heartbeat_timeout_s_ * 1e9), home_from_autopilot_};
    gp.datagrams = endpoint_.transport == mav::Transport::kUdpIn || endpoint_.transport == mav::Transport::kUdpOut;
    signing_ = make_signing(o, drone);
    const geo::EnuFrame home(geo::Geodetic{svc.config().home().lat_deg(), svc.config().home().lon_deg(),
                                           svc.config().home().alt_m()});
    station_ = std::make_unique<mav::GroundStation>(
        home, gp, signing_, [this](const uint8_t* d, size_t n) { link_->write(d, n); }, *this);
    spdlog::info("MAVLink link {} for drone '{}' (heartbeat timeout {:.1f} s, HOME from {})", endpoint_.str(),
                 drone_id_, heartbeat_timeout_s_, home_from_autopilot_ ? "the autopilot" : "the config");
  }

  void run_io() {
    uint8_t buf[2048];
    auto& c_bytes = svc_.health().counter("bytes");
    auto& c_frames = svc_.health().counter("frames");
    auto& c_crc = svc_.health().counter("crc_errors");
    auto& c_resyncs = svc_.health().counter("resyncs");
    auto& c_truncated = svc_.health().counter("truncated_datagrams");
    auto& c_drops = svc_.health().counter("drops");
    auto& c_poses = svc_.health().counter("poses");
    auto& c_other = svc_.health().counter("other_systems");
    auto& c_lost = svc_.health().counter("link_losses");
    auto& c_reboots = svc_.health().counter("autopilot_reboots");
    auto& c_sigs = svc_.health().counter("signature_errors");
    auto& c_signed = svc_.health().counter("signed_frames");
    auto& c_unsigned_ok = svc_.health().counter("unsigned_accepted");
    auto& c_unsigned_rej = svc_.health().counter("unsigned_rejected");
    auto& c_bad_sig = svc_.health().counter("bad_signature");
    auto& c_replayed = svc_.health().counter("replayed");
    auto& c_stale = svc_.health().counter("stale_timestamp");
    auto& c_streams = svc_.health().counter("too_many_signing_streams");
    auto& c_reconnects = svc_.health().counter("reconnects");
    auto& c_timesync = svc_.health().counter("timesync_samples");
    auto& c_systime = svc_.health().counter("system_time_samples");
    auto& c_time_source = svc_.health().counter("time_source");  // 0 none 1 arrival 2 SYSTEM_TIME 3 TIMESYNC
    auto& c_home_ignored = svc_.health().counter("home_changes_ignored");
    while (!svc_.stopping()) {
      const size_t n = link_->read(buf, sizeof buf, std::chrono::milliseconds(100));
      const int64_t mono_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                  std::chrono::steady_clock::now().time_since_epoch())
                                  .count();
      station_->on_read(buf, n, SystemClock::instance().now_ns(), mono_ns);
      const auto& d = station_->decoder_stats();
      const auto& tracker = station_->tracker();
      c_bytes = d.bytes;
      c_frames = d.frames;
      c_crc = d.crc_errors;
      c_resyncs = d.resyncs;
      c_truncated = d.truncated;
      c_drops = d.dropped;
      c_poses = published_;
      c_other = tracker.stats().other_systems;
      c_lost = tracker.stats().link_losses;
      c_reboots = tracker.time_map().reboots();
      c_sigs = d.signature_errors;
      c_signed = d.signed_frames;
      c_unsigned_ok = d.unsigned_accepted;
      c_unsigned_rej = d.unsigned_rejected;
      c_bad_sig = d.bad_signature;
      c_replayed = d.replayed;
      c_stale = d.stale_timestamp;
      c_streams = d.too_many_streams;
      c_reconnects = link_->stats().connects > 0 ? link_->stats().connects - 1 : 0;
      c_timesync = tracker.time_map().stats().timesync_samples;
      c_systime = tracker.time_map().stats().system_time_samples;
      c_time_source = static_cast<uint64_t>(tracker.time_map().source());
      c_home_ignored = tracker.stats().home_changes_ignored;
    }
    if (signing_) {
      const auto& d = station_->decoder_stats();
      spdlog::info("MAVLink signing: {} signed frames accepted, {} unsigned accepted, {} unsigned rejected, {} bad "
                   "signature, {} replayed, {} stale timestamp, {} over the stream limit",
                   d.signed_frames, d.unsigned_accepted, d.unsigned_rejected, d.bad_signature, d.replayed,
                   d.stale_timestamp, d.too_many_streams);
    }
  }

 private:
  // --- what the ground station tells: logs, health, DronePose ---
  void on_link_up(uint8_t sysid, bool regained) override {
    spdlog::info("autopilot sysid {} link {}", sysid, regained ? "regained" : "up");
    svc_.health().set_state(uavloc_SERVICE_RUNNING);
  }

  void on_link_lost() override {
    spdlog::warn("autopilot link lost (no heartbeat for {:.1f} s)", heartbeat_timeout_s_);
    svc_.health().set_state(uavloc_SERVICE_DEGRADED);
    svc_.health().error("autopilot link lost");
  }

  void on_autopilot_home(const geo::Geodetic& h, double from_config_m) override {
    if (home_from_autopilot_) {
      spdlog::info("ENU origin: the autopilot's HOME ({:.7f}, {:.7f}, {:.2f} m), {:.1f} m from the config's",
                   h.lat_deg, h.lon_deg, h.alt_m, from_config_m);
    } else if (from_config_m > 1.0) {
      spdlog::warn("autopilot HOME is {:.1f} m from the config's HOME; poses use the config's", from_config_m);
    }
  }

  void on_time_source(mav::TimeSource source, int64_t offset_ns) override {
    spdlog::info("autopilot time from {} (offset {:.3f} s)", mav::to_string(source),
                 static_cast<double>(offset_ns) * 1e-9);
  }

  void on_reboot() override {
    spdlog::warn("autopilot rebooted (boot time went back): time re-synchronising, streams re-requested");
  }

  void on_unsigned_accepted() override {
    spdlog::warn("unsigned MAVLink frames accepted (no --require-signing): counted in unsigned_accepted");
  }

  // Logged once per reason (the counters carry the rest): a flood of forged frames must not flood
  // the log.
  void on_rejected(mav::SigningReject why, const mavlink_message_t& m) override {
    auto& logged = reject_logged_[static_cast<size_t>(why)];
    if (logged) return;
    logged = true;
    spdlog::warn("MAVLink frame rejected: {} (sysid {} compid {} msgid {}{}); further ones only counted",
                 to_string(why),
                 static_cast<int>(m.sysid), static_cast<int>(m.compid), static_cast<uint32_t>(m.msgid),
                 (m.incompat_flags & MAVLINK_IFLAG_SIGNED) ? ", link id " + std::to_string(m.signature[0]) : "");
  }

  void on_pose(const mav::Pose& p) override {
    uavloc_DronePose s{};
    dds::copy_str(s.drone_id, drone_id_);
    s.stamp_ns = p.stamp_ns;
    s.x_m = p.enu_m.x();
    s.y_m = p.enu_m.y();
    s.z_m = p.enu_m.z();
    s.lat_deg = p.geodetic.lat_deg;
    s.lon_deg = p.geodetic.lon_deg;
    s.alt_amsl_m = p.geodetic.alt_m;
    s.alt_rel_m = p.alt_rel_m;
    s.vx_mps = p.vel_enu_mps.x();
    s.vy_mps = p.vel_enu_mps.y();
    s.vz_mps = p.vel_enu_mps.z();
    s.fix_type = p.fix_type;
    s.h_acc_m = p.h_acc_m;
    s.v_acc_m = p.v_acc_m;
    s.link = p.link == mav::Link::kOk ? uavloc_LINK_OK
                                      : (p.link == mav::Link::kLost ? uavloc_LINK_LOST : uavloc_LINK_UNKNOWN);
    s.usable = p.usable;
    s.armed = p.armed;
    s.seq = static_cast<uint32_t>(published_);
    poses_.write(s);
    ++published_;
  }

  Service& svc_;
  mav::Endpoint endpoint_;
  std::string drone_id_;
  std::unique_ptr<mav::ByteLink> link_;
  double heartbeat_timeout_s_;
  bool home_from_autopilot_;
  std::shared_ptr<mav::Signing> signing_;  // null without a key
  std::unique_ptr<mav::GroundStation> station_;
  RunFollower run_;                     // the mission run stamped on every pose
  RunStampedWriter<uavloc_DronePose> poses_;
  uint64_t published_ = 0;
  std::array<bool, 5> reject_logged_{};  // per mav::SigningReject
};

}  // namespace

int main(int argc, char** argv) {
  ShutdownSignal shutdown;
  CLI::App app{
      "uavloc-gateway-mavlink: bridges the drone's autopilot (MAVLink v1/v2) onto the DronePose topic.\n"
      "Acts as a ground station: heartbeats and TIMESYNC at 1 Hz, requests GLOBAL_POSITION_INT/GPS_RAW_INT at 10 Hz,\n"
      "HOME_POSITION and SYSTEM_TIME at 1 Hz; stamps poses with the autopilot's measurement time in station UTC."};
  Options o;
  add_common_options(app, o.common);
  app.add_option("--url", o.url, "MAVLink link: udpin://ADDR:PORT (listen), udpout://HOST:PORT, tcp://HOST:PORT (client, reconnects), "
                 "serial://DEVICE:BAUD (reopens after unplug) (default: config drone.mavlink_url)");
  app.add_option("--drone", o.drone,
                 "Drone id in DronePose; its config entry gives the link, sysid, HOME source, signing "
                 "and heartbeat settings (default: the config's first drone)");
  app.add_option("--sysid", o.sysid, "Autopilot system id to follow (default: config, 0 = first autopilot heard)")
      ->check(uavloc::cli::range(0, 255));
  app.add_option("--heartbeat-timeout", o.heartbeat_timeout_s,
                 "Seconds without heartbeat before the link is lost (default: config drone.heartbeat_timeout_s, 3)")
      ->check(uavloc::cli::positive());
  app.add_flag("--home-from-autopilot", o.home_from_autopilot,
               "ENU origin = the autopilot's HOME_POSITION (default: config drone.home_from_autopilot, else "
               "station.home)");
  app.add_option("--signing-key", o.signing_key_file,
                 "MAVLink 2 signing: the 32-byte secret key file (32 raw bytes or 64 hex digits); signed frames are "
                 "verified, what we send is signed (default: config drone.mavlink_signing_key_file, none)");
  app.add_flag("--require-signing", o.require_signing,
               "Reject unsigned frames (MAVLink 1 included); needs a key (default: config "
               "drone.mavlink_require_signing; without it unsigned frames are accepted and counted)");
  app.add_option("--signing-link-id", o.signing_link_id, "Link id in the signatures we send (default 0)")
      ->check(uavloc::cli::range(0, 255));
  CLI11_PARSE(app, argc, argv);
  setup_logging(o.common.log_level, "gateway-mavlink");
  return run_main("gateway-mavlink", [&] {
    const auto cfg = config::load(o.common.config_path);
    Service svc("gateway-mavlink", o.common, cfg, shutdown);
    Gateway gw(svc, o, drone_or_first(cfg, o.drone, "MAVLink settings"));
    std::thread io([&] {
      try {
        gw.run_io();
      } catch (const std::exception& e) {
        spdlog::critical("MAVLink I/O: {}", e.what());
        svc.stop();
      }
    });
    const int rc = svc.run();
    io.join();
    return rc;
  });
}
