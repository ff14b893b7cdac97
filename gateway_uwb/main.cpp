// uavloc-gateway-uwb: the drone's DWM1001 UWB tag (PANS firmware, serial) -> RangeSample.
//
// The device is read on its own thread (DeviceLink: open with retries and backoff, then the mode's
// session: TLV polling, or shell handshake + lec streaming and stop + quit on exit) which also writes the samples (Cyclone writers
// are thread-safe); the main thread runs the Service loop (health, signals) and mirrors the
// device counters into ServiceHealth.
#include <CLI/CLI.hpp>

#include "uavloc/runtime/cli_checks.hpp"
#include <spdlog/spdlog.h>

#include <atomic>
#include <cmath>
#include <map>
#include <thread>

#include "uavloc/runtime/admission.hpp"
#include "uavloc/runtime/service.hpp"
#include "uavloc/uwb/device_link.hpp"
#include "uavloc/uwb/range_mapper.hpp"
#include "uavloc/uwb/serial_port.hpp"

namespace {

using namespace uavloc;

constexpr const char* kKind = "gateway-uwb";

struct Options {
  CommonOptions common;
  std::string device;
  std::string drone;
  int baud = 0;  // 0: from the config
  std::string mode;            // empty: config drone.uwb_mode
  double poll_hz = 0;          // 0: config drone.uwb_poll_hz
  double max_distance_m = 0;   // 0: config drone.uwb_max_range_m
  bool allow_unknown = false;  // or config drone.uwb_allow_unknown
  double latency_ms = -1;      // < 0: config drone.uwb_latency_ms, else the mode's default
  double epoch_hz = 0;         // 0: config drone.uwb_epoch_hz
  std::string epoch_clock;     // "on"/"off"; empty: config drone.uwb_epoch_clock
};

// Publishes mapped ranges; called on the device thread.
class RangePublisher {
 public:
  RangePublisher(Service& svc, std::string drone_id, uwb::RangeMapper& mapper, const RunFollower& run)
      : drone_id_(std::move(drone_id)), mapper_(mapper), pub_(svc.participant(), run) {}

  void flush() { pub_.flush(); }

  void on_epoch(const uwb::Epoch& epoch, int64_t arrival_ns) {
    for (const auto& m : mapper_.map(epoch, arrival_ns)) {
      uavloc_RangeSample s{};
      dds::copy_str(s.drone_id, drone_id_);
      dds::copy_str(s.gd_id, m.gd_id);
      s.stamp_ns = m.stamp_ns;
      s.slant_m = m.slant_m;
      s.quality = m.quality;
      s.seq = m.seq;
      s.uwb_address = m.uwb_address;
      dds::copy_str(s.source, m.source);
      pub_.write(s);
    }
  }

 private:
  std::string drone_id_;
  uwb::RangeMapper& mapper_;
  RunStampedWriter<uavloc_RangeSample> pub_;  // stamped with the mission run
};

void mirror(Health& h, uwb::Mode mode, const uwb::StreamStats& stats, const uwb::RangeMapper& mapper,
            const uwb::DeviceLink& link) {
  stats.for_each(mode, [&](const std::string& name, uint64_t v) { h.counter(name) = v; });
  h.counter("unknown_address") = mapper.unknown_addresses();
  h.counter("published") = mapper.mapped();
  h.set_state(link.state() == uwb::DeviceLink::State::kStreaming ? uavloc_SERVICE_RUNNING
                                                                 : uavloc_SERVICE_DEGRADED);
  if (auto e = link.last_error(); !e.empty()) h.error(e);
}

int run(const Options& o, ShutdownSignal& shutdown) {
  const auto cfg = config::load(o.common.config_path);
  const config::Drone& drone = drone_or_first(cfg, o.drone, "UWB settings");
  const std::string drone_id = o.drone.empty() ? drone.id() : o.drone;

  uwb::LinkOptions lo;
  lo.device = o.device.empty() ? drone.uwb_device() : o.device;
  lo.baud = o.baud > 0 ? o.baud : static_cast<int>(drone.uwb_baud());
  if (!uwb::is_supported_baud(lo.baud)) {
    throw std::runtime_error("baud rate " + std::to_string(lo.baud) + " (from the config's drone '" +
                             drone.id() + "') is not a standard serial rate");
  }
  const std::string mode_name = o.mode.empty() ? drone.uwb_mode() : o.mode;
  const auto mode = uwb::parse_mode(mode_name);
  if (!mode) {
    throw std::runtime_error("config drone '" + drone.id() + "': uwb_mode '" + mode_name +
                             "' is not one of tlv, shell, lines, auto");
  }
  lo.mode = *mode;
  lo.session.format = lo.mode == uwb::Mode::kLines ? uwb::Format::kLines : uwb::Format::kLec;
  const double max_m = o.max_distance_m > 0 ? o.max_distance_m : drone.uwb_max_range_m();
  if (!(max_m > 0)) {
    throw std::runtime_error("config drone '" + drone.id() + "': uwb_max_range_m must be > 0");
  }
  lo.session.limits.max_distance_m = max_m;
  const double poll_hz = o.poll_hz > 0 ? o.poll_hz : drone.uwb_poll_hz();
  if (!(poll_hz > 0 && poll_hz <= 1000)) {
    throw std::runtime_error("config drone '" + drone.id() + "': uwb_poll_hz must be in (0, 1000]");
  }
  lo.session.poll_period = std::chrono::milliseconds(std::max<long>(1, std::lround(1000.0 / poll_hz)));
  lo.session.response_timeout = std::max(std::chrono::milliseconds(200), 2 * lo.session.poll_period);
  // The device loop ticks the session when data arrive or after lo.poll_period: a module that
  // answers at once leaves only the tick to send the next request, so it must be finer than the
  // request period (else requests go out every 50 ms whatever --poll-hz says).
  lo.poll_period =
      std::min(lo.poll_period, std::max(std::chrono::milliseconds(1), lo.session.poll_period / 4));
  const bool allow_unknown = o.allow_unknown || drone.uwb_allow_unknown();
  const double epoch_hz = o.epoch_hz > 0 ? o.epoch_hz : drone.uwb_epoch_hz();
  if (!(epoch_hz > 0 && epoch_hz <= 1000)) {
    throw std::runtime_error("config drone '" + drone.id() + "': uwb_epoch_hz must be in (0, 1000]");
  }
  lo.session.epoch_clock = o.epoch_clock.empty() ? drone.uwb_epoch_clock() : o.epoch_clock == "on";
  lo.session.clock.epoch_hz = epoch_hz;

  std::map<uint16_t, std::string> gds;
  for (const auto& gd : cfg.gd()) gds[static_cast<uint16_t>(gd.uwb_address())] = gd.id();
  const double latency_ms = o.latency_ms >= 0            ? o.latency_ms
                            : drone.has_uwb_latency_ms() ? drone.uwb_latency_ms()
                                                         : uwb::default_latency_ms(lo.mode, lo.baud, poll_hz);
  const char* latency_from = o.latency_ms >= 0 ? "--latency-ms" : drone.has_uwb_latency_ms() ? "config" : "default";
  const auto latency_ns = static_cast<int64_t>(latency_ms * 1e6);

  Service svc(kKind, o.common, cfg, shutdown);
  uwb::RangeMapper mapper(gds, latency_ns, allow_unknown);
  RunFollower run(svc.participant(), svc.health(), cfg.mission().mission_id(), configured_run_id(o.common));
  RangePublisher publisher(svc, drone_id, mapper, run);
  svc.on_readable(run.condition(), [&] {
    run.poll();
    publisher.flush();
  });
  svc.every(std::chrono::milliseconds(200), [&] { publisher.flush(); });
  uwb::StreamStats stats;
  uwb::DeviceLink link(lo, SystemClock::instance(), stats,
                       [&](const uwb::Epoch& e, int64_t arrival_ns) { publisher.on_epoch(e, arrival_ns); });
  spdlog::info("drone '{}': UWB device {} ({} baud, mode {}{}), {} GDs{}, latency {:.1f} ms ({}), "
               "max {} m, epoch clock {}",
               drone_id, lo.device, lo.baud, mode_name,
               lo.mode == uwb::Mode::kTlv || lo.mode == uwb::Mode::kAuto
                   ? fmt::format(", poll {} Hz", poll_hz)
                   : std::string(),
               gds.size(), allow_unknown ? " (unknown addresses published)" : "", latency_ms,
               latency_from, max_m,
               lo.session.epoch_clock ? fmt::format("on ({} Hz epochs)", epoch_hz) : std::string("off"));

  std::atomic<bool> io_failed{false};
  std::thread io([&] {
    try {
      link.run([&] { return shutdown.requested(); });
    } catch (const std::exception& e) {
      spdlog::critical("UWB device thread: {}", e.what());
      svc.health().error(e.what());
      io_failed = true;
      svc.stop();
    }
  });
  // Whatever happens below, the device thread is stopped (and the module left in TLV mode) while
  // the Service still exists.
  struct JoinOnExit {
    ShutdownSignal& s;
    std::thread& t;
    ~JoinOnExit() {
      s.request();
      if (t.joinable()) t.join();
    }
  } join_on_exit{shutdown, io};

  svc.health().set_state(uavloc_SERVICE_DEGRADED);  // until the device streams
  svc.every(std::chrono::milliseconds(250), [&] { mirror(svc.health(), lo.mode, stats, mapper, link); });
  const int rc = svc.run();
  shutdown.request();
  io.join();
  mirror(svc.health(), lo.mode, stats, mapper, link);
  svc.health().set_state(uavloc_SERVICE_STOPPING);
  spdlog::info("stopped: {} bytes, {} lines, {} ranges, {} published, {} unknown address, "
               "{} reconnects",
               stats.bytes.load(), stats.lines.load(), stats.ranges.load(), mapper.mapped(),
               mapper.unknown_addresses(), stats.reconnects.load());
  return io_failed ? EXIT_FAILURE : rc;
}

}  // namespace

int main(int argc, char** argv) {
  ShutdownSignal shutdown;
  CLI::App app{
      "uavloc-gateway-uwb: bridges the drone's UWB tag (DecaWave DWM1001, PANS firmware, UART) onto\n"
      "the RangeSample topic, one sample per anchor (GD) distance.\n"
      "TLV mode: polls dwm_loc_get (0C 00) at --poll-hz and decodes the 0x49 ranging block (distances\n"
      "in mm, quality carried). Shell mode: enters the PANS shell (\"\\r\\r\"), streams 'lec', parses every\n"
      "line; on exit stops the stream and sends 'quit' so the module is back in TLV mode. Auto: one TLV\n"
      "probe; an answer selects tlv, else shell. A missing or vanished device is reopened with backoff\n"
      "(100 ms doubling to 2 s). UWB addresses map to GD ids through the station config's gd list;\n"
      "stamps are arrival time minus the pipeline latency (config drone.uwb_latency_ms, or the mode's\n"
      "measured default); with the epoch clock (on by default) the epoch times come from the recovered\n"
      "periodic grid of PANS epochs (--epoch-hz) once locked. Every setting defaults to the config's\n"
      "drone (uwb_* fields)."};
  Options o;
  add_common_options(app, o.common);
  app.add_option("--device", o.device,
                 "Serial device of the tag, e.g. /dev/ttyACM0 or the simulator's pty link "
                 "(default: the config's drone.uwb_device)");
  app.add_option("--drone", o.drone, "Drone id in RangeSample (default: the config's first drone)");
  app.add_option("--baud", o.baud, "Serial baud rate (default: the config's drone.uwb_baud, 115200)")
      ->check(CLI::Validator(
          [](std::string& s) {
            try {
              return uwb::is_supported_baud(std::stoi(s)) ? std::string() : "not a standard baud rate: " + s;
            } catch (const std::exception&) {
              return "not a number: " + s;
            }
          },
          "BAUD"));
  app.add_option("--mode", o.mode,
                 "Device protocol: 'tlv' = binary API, dwm_loc_get polled; 'shell' = PANS shell, lec "
                 "streaming; 'lines' = a board that prints '<hex address>,<distance_m>[,<quality>]' "
                 "lines unprompted; 'auto' = probe with one TLV request (default: the config's "
                 "drone.uwb_mode, auto)")
      ->check(CLI::IsMember({"tlv", "shell", "lines", "auto"}));
  app.add_option("--poll-hz", o.poll_hz,
                 "TLV mode: dwm_loc_get requests per second (default: the config's drone.uwb_poll_hz, 20)")
      ->check(uavloc::cli::range(0.1, 1000));
  app.add_option("--max-distance-m", o.max_distance_m,
                 "Distances above this are rejected, counted in 'rejected' (default: the config's "
                 "drone.uwb_max_range_m, 100)")
      ->check(uavloc::cli::range(0.1, 10000));
  app.add_flag("--allow-unknown", o.allow_unknown,
               "Publish ranges from addresses that are no configured GD, as gd_id \"uwb-<addr>\" "
               "(default: the config's drone.uwb_allow_unknown)");
  app.add_option("--latency-ms", o.latency_ms,
                 "Pipeline latency subtracted from arrival stamps (default: the config's "
                 "drone.uwb_latency_ms when set, else the mode's measured default, e.g. 37 ms for tlv "
                 "at 20 Hz and 16 ms for shell at 115200 baud)")
      ->check(uavloc::cli::range(0, 10000));
  app.add_option("--epoch-hz", o.epoch_hz,
                 "PANS epoch rate in station time, for the epoch clock: the tag's update rate, x the "
                 "simulator's --speed (default: the config's drone.uwb_epoch_hz, 10)")
      ->check(uavloc::cli::range(0.1, 1000));
  app.add_option("--epoch-clock", o.epoch_clock,
                 "'on': once locked onto the periodic PANS epochs, stamp ranges on the recovered "
                 "grid; 'off': arrival (shell, lines) or poll-bracket (tlv) stamps (default: the "
                 "config's drone.uwb_epoch_clock, on)")
      ->check(CLI::IsMember({"on", "off"}));
  CLI11_PARSE(app, argc, argv);
  setup_logging(o.common.log_level, kKind);
  return run_main(kKind, [&] { return run(o, shutdown); });
}
