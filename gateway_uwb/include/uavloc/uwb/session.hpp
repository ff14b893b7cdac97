#pragma once
// Sessions: the protocol spoken over an open device descriptor, one object per connection.
//
// A Session gets every chunk read from the device (with its arrival time) and a periodic tick; it
// writes its own commands to the descriptor, turns lines into Epochs through the parser of its
// format and hands them to the EpochSink with the arrival time of the line's last byte. Modes plug
// in here (make_session): `shell` (PANS shell streaming, the handshake below), `lines` (a passive
// line stream, no handshake), `tlv` (binary API, dwm_loc_get polled, see TlvSession) and `auto`
// (probe with one TLV request: a TLV answer -> tlv, otherwise the shell handshake).
//
// ShellSession states:
//   kIdle --start()--> kHandshake: sent "\r\r" (PANS enters its shell on two CRs within a second;
//       if it was already in the shell, or streaming, the CRs stop the stream and print prompts)
//   kHandshake --"dwm> " seen--> kStreaming: sent "<command>\r" (lec); lines before the prompt are
//       dropped (banner)
//   kHandshake --handshake_timeout without prompt--> kHandshake: "\r\r" again (handshake_retries)
//   kStreaming --stream_idle_timeout without a byte--> kHandshake (stream_restarts): a rebooted
//       module is back in TLV mode and silent; re-entering the shell is harmless otherwise
//   kStreaming --a boot banner line ("DWM1001 ...")--> kHandshake (device_resets): the module
//       rebooted and is back in its shell without our stream
//   kStreaming --stop()--> kStopped: sent "\r" (stops the stream) then "quit\r" (back to TLV mode),
//       so the module is left as it boots. stop() in kHandshake sends nothing: the module may still
//       be in TLV mode, where shell text would be read as TLV frames.
// In kStreaming, empty lines and the echo of the command are ignored; every other line is parsed.
//
// Thread-safety: a session is used by one thread (the device thread); StreamStats is atomic so
// other threads may read it at any time.
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "uavloc/uwb/epoch_clock.hpp"
#include "uavloc/uwb/line_assembler.hpp"
#include "uavloc/uwb/parsers.hpp"
#include "uavloc/uwb/rate_limiter.hpp"
#include "uavloc/uwb/tlv.hpp"

namespace uavloc::uwb {

enum class Mode : uint8_t { kShell, kLines, kTlv, kAuto };
std::string_view to_string(Mode m);  // "shell", "lines", "tlv", "auto"
std::optional<Mode> parse_mode(std::string_view name);

// Cumulative counters of a device stream (across reconnects when shared by DeviceLink).
struct StreamStats {
  std::atomic<uint64_t> bytes{0};
  std::atomic<uint64_t> lines{0};           // complete lines, ignored ones included
  std::atomic<uint64_t> overlong_lines{0};  // discarded by the line-length cap
  std::atomic<uint64_t> epochs{0};          // lines that held a record
  std::atomic<uint64_t> ranges{0};          // ranges that passed parsing and the value checks
  std::atomic<uint64_t> rejected{0};        // distances dropped by the value checks
  std::array<std::atomic<uint64_t>, kParseErrorCount> parse{};  // by ParseError
  std::atomic<uint64_t> handshakes{0};          // shell entered and streaming started
  std::atomic<uint64_t> handshake_retries{0};
  std::atomic<uint64_t> stream_restarts{0};
  std::atomic<uint64_t> open_failures{0};
  std::atomic<uint64_t> disconnects{0};  // read error, EOF or hang-up on an open device
  std::atomic<uint64_t> reconnects{0};   // successful opens after the first
  std::atomic<uint64_t> gap_ms{0};       // total time from a device loss until it streamed again
  std::atomic<uint64_t> device_resets{0};  // boot banners seen mid-stream
  // TLV mode.
  std::atomic<uint64_t> tlv_requests{0};
  std::atomic<uint64_t> tlv_timeouts{0};  // requests without a complete response in time
  std::atomic<uint64_t> tlv_repeats{0};   // responses identical to the previous one (same epoch)
  std::array<std::atomic<uint64_t>, tlv::kStatusCount + 1> tlv_status{};  // by code; [6]: other
  // Epoch clock (EpochClock, when SessionOptions::epoch_clock).
  std::atomic<uint64_t> clock_locked{0};       // 1 while stamps come from the recovered grid
  std::atomic<uint64_t> clock_locks{0};        // acquisitions that locked (every session)
  std::atomic<uint64_t> clock_refits{0};       // fits restarted after a jump, still locked
  std::atomic<uint64_t> clock_stamps{0};       // epochs stamped from the grid
  std::atomic<uint64_t> clock_abs_corr_us{0};  // sum of |grid stamp - fallback stamp|
  // Auto mode: the protocol the first probe found (kAuto until then); for_each(kAuto) reports
  // that mode's counters.
  std::atomic<Mode> detected{Mode::kAuto};

  uint64_t parse_errors(ParseError e) const { return parse[static_cast<size_t>(e)].load(); }
  void count_status(uint8_t code) { ++tlv_status[std::min<size_t>(code, tlv::kStatusCount)]; }
  // Calls fn for every counter of `mode`, named as in ServiceHealth: "bytes", ...,
  // "parse_truncated", ..., "tlv_err_busy", "clock_locked", "clock_relocks" (locks after the
  // first + refits), "clock_corr_us" (mean |grid stamp - fallback stamp|). Shell-only counters
  // are left out in tlv mode and TLV ones in shell/lines mode, so that all fit in ServiceHealth's
  // 32 counters (tlv: 28 + the gateway's 2). Auto: until the probe decided, the common ones and
  // the probe's tlv_requests/tlv_timeouts; then the detected mode's (shell: + those two).
  void for_each(Mode mode, const std::function<void(const std::string& name, uint64_t value)>& fn) const;
};

using EpochSink = std::function<void(const Epoch& epoch, int64_t arrival_ns)>;

struct SessionOptions {
  Format format = Format::kLec;  // shell: the streaming command (lec, les, lep); lines: the parser
  ParseLimits limits;
  size_t max_line_bytes = LineAssembler::kDefaultMaxLineBytes;
  std::chrono::milliseconds handshake_timeout{2000};
  std::chrono::milliseconds stream_idle_timeout{5000};  // 0: never restart
  std::chrono::milliseconds error_log_period{1000};     // at most one log per error kind per period
  // TLV mode.
  std::chrono::milliseconds poll_period{50};        // one dwm_loc_get per period (20 Hz)
  std::chrono::milliseconds response_timeout{200};  // an unanswered request is given up
  std::chrono::milliseconds probe_timeout{500};     // auto: wait this long for a TLV answer
  // Epoch clock recovery: stamps on the periodic grid of PANS epochs once locked (EpochClock);
  // brackets: lines [arrival - half a period, arrival], TLV [the last answered request that did
  // not hold the epoch, arrival]. Off (or not locked): the stamping described per session.
  bool epoch_clock = false;
  EpochClockOptions clock;  // clock.epoch_hz: the epoch rate in station time
};

// An EpochClock over a session's epochs, accounting in StreamStats and logging lock changes.
class EpochStamper {
 public:
  EpochStamper(const SessionOptions& opt, StreamStats& stats);
  ~EpochStamper();
  EpochStamper(const EpochStamper&) = delete;
  EpochStamper& operator=(const EpochStamper&) = delete;
  // The stamp of a new epoch: the grid's when enabled and locked, else fallback_ns.
  int64_t stamp(int64_t earliest_ns, int64_t latest_ns, int64_t fallback_ns);
  void reset();  // the device was reset or the stream restarted
  bool enabled() const { return enabled_; }

 private:
  bool enabled_;
  EpochClock clock_;
  StreamStats& stats_;
  uint64_t relocks_seen_ = 0;
  bool was_locked_ = false;
};

// Parses complete lines of one format: counts, logs parse errors at a bounded rate (with the
// count since the last report), delivers every recognised record to the sink.
class LineHandler {
 public:
  LineHandler(const SessionOptions& opt, StreamStats& stats, EpochSink sink);
  void handle(std::string_view line, int64_t arrival_ns);
  void reset_clock() { stamper_.reset(); }

 private:
  Format format_;
  ParseLimits limits_;
  StreamStats& stats_;
  EpochSink sink_;
  RateLimiter log_limiter_;
  EpochStamper stamper_;
  int64_t half_period_ns_;
};

class Session {
 public:
  virtual ~Session() = default;
  virtual void start(int64_t now_ns) = 0;
  virtual void on_bytes(std::string_view bytes, int64_t arrival_ns) = 0;
  virtual void on_tick(int64_t now_ns) = 0;
  // Leaves the device sane before the descriptor is closed.
  virtual void stop() = 0;
  virtual bool streaming() const = 0;
};

class ShellSession final : public Session {
 public:
  enum class State : uint8_t { kIdle, kHandshake, kStreaming, kStopped };

  // fd: an open device; not owned, must outlive the session.
  ShellSession(int fd, SessionOptions opt, StreamStats& stats, EpochSink sink);

  void start(int64_t now_ns) override;
  void on_bytes(std::string_view bytes, int64_t arrival_ns) override;
  void on_tick(int64_t now_ns) override;
  void stop() override;
  bool streaming() const override { return state_ == State::kStreaming; }
  State state() const { return state_; }

  // What the session writes, exposed for tests.
  static constexpr std::string_view kEnterShell = "\r\r";
  static constexpr std::string_view kStopStream = "\r";
  static constexpr std::string_view kQuit = "quit\r";

 private:
  void send_handshake(int64_t now_ns);
  void enter_streaming(int64_t now_ns);
  void on_line(std::string_view line, int64_t arrival_ns);
  bool is_boot_banner(std::string_view line) const;
  // Index just past a complete prompt in `bytes` (matching across chunks), or npos.
  size_t find_prompt(std::string_view bytes);

  int fd_;
  SessionOptions opt_;
  StreamStats& stats_;
  LineAssembler assembler_;
  LineHandler handler_;
  std::string command_;
  State state_ = State::kIdle;
  size_t prompt_matched_ = 0;
  int64_t handshake_sent_ns_ = 0;
  int64_t last_byte_ns_ = 0;
};

// No handshake: every line read is parsed with the configured format.
class LinesSession final : public Session {
 public:
  LinesSession(SessionOptions opt, StreamStats& stats, EpochSink sink);
  void start(int64_t) override {}
  void on_bytes(std::string_view bytes, int64_t arrival_ns) override;
  void on_tick(int64_t) override {}
  void stop() override {}
  bool streaming() const override { return true; }

 private:
  StreamStats& stats_;
  LineAssembler assembler_;
  LineHandler handler_;
};

// Binary TLV API. States:
//   kIdle --start()--> kPolling: one dwm_loc_get (0C 00) every poll_period, never two outstanding.
//   A response (any status) ends the outstanding request; status != 0 is counted by code
//   (tlv_err_<name>); a response identical to the previous one is the same PANS epoch polled
//   twice and counted in tlv_repeats, not delivered. No complete response within
//   response_timeout: tlv_timeouts (+ a partial frame dropped as parse_truncated); polling goes
//   on, which is also how a rebooting module (silent, then answering again) is ridden out.
//   Shell text on the wire ("dwm> " prompt, a lec line or the boot banner): the module is in its shell, not
//   in TLV mode; "\r" (stops a stream) and "quit\r" are sent to bring it back (device_resets for
//   a banner).
//   streaming() holds once a response arrived and fewer than 3 requests in a row timed out.
//   stop(): nothing to send -- the module stays in TLV mode, as it boots; a late answer to the
//   last request is harmless.
class TlvSession final : public Session {
 public:
  TlvSession(int fd, SessionOptions opt, StreamStats& stats, EpochSink sink);
  void start(int64_t now_ns) override;
  void on_bytes(std::string_view bytes, int64_t arrival_ns) override;
  void on_tick(int64_t now_ns) override;
  void stop() override { stopped_ = true; }
  bool streaming() const override { return answered_ && consecutive_timeouts_ < 3 && !stopped_; }

  static constexpr std::string_view kShellExit = "\rquit\r";

 private:
  void send_request(int64_t now_ns);
  void on_response(const tlv::Response& r, int64_t arrival_ns);
  int64_t epoch_time_ns(int64_t arrival_ns) const;
  void account_errors(int64_t now_ns);

  int fd_;
  SessionOptions opt_;
  StreamStats& stats_;
  EpochSink sink_;
  tlv::TlvDecoder decoder_;
  RateLimiter log_limiter_;
  std::string last_raw_;
  std::string text_tail_;  // the last bytes, to spot shell text across reads
  bool outstanding_ = false;
  bool answered_ = false;
  bool stopped_ = false;
  int consecutive_timeouts_ = 0;
  int64_t sent_ns_ = 0;
  int64_t prev_sent_ns_ = 0;  // the request before sent_ns_ (0: none)
  int64_t answered_sent_ns_ = 0;  // the last request that was answered (0: none)
  EpochStamper stamper_;
  int64_t next_poll_ns_ = 0;
  int64_t last_shell_exit_ns_ = 0;
};

// Probes once with dwm_loc_get: a TLV response within probe_timeout -> a TlvSession; anything else
// (silence, shell text, a lec stream) -> a ShellSession. The chosen session then runs as usual.
class AutoSession final : public Session {
 public:
  AutoSession(int fd, SessionOptions opt, StreamStats& stats, EpochSink sink);
  void start(int64_t now_ns) override;
  void on_bytes(std::string_view bytes, int64_t arrival_ns) override;
  void on_tick(int64_t now_ns) override;
  void stop() override;
  bool streaming() const override { return inner_ && inner_->streaming(); }
  // kAuto while probing, then kTlv or kShell.
  Mode detected() const { return detected_; }

 private:
  void choose(Mode m, int64_t now_ns);

  int fd_;
  SessionOptions opt_;
  StreamStats& stats_;
  EpochSink sink_;
  tlv::TlvDecoder probe_;
  std::unique_ptr<Session> inner_;
  Mode detected_ = Mode::kAuto;
  int64_t probe_sent_ns_ = 0;
};

std::unique_ptr<Session> make_session(Mode mode, int fd, const SessionOptions& opt,
                                      StreamStats& stats, EpochSink sink);

// The default pipeline latency (ms) subtracted from arrival stamps when the config sets none: how
// old a range is when its last byte arrives, from the PANS timing and the UART transfer time
// (10 bits per byte at `baud`, 8N1):
//   shell: the location engine's solve (le_us ~3 ms in PANS output) + a 4-anchor lec line with POS
//          (~150 bytes: 13.0 ms at 115200); lec is printed as soon as the epoch is solved.
//   tlv:   the location engine + dwm_loc_get's 2-byte request. The epoch's age when polled (up to
//          one epoch: the module answers with its latest) is not a constant: TlvSession stamps new
//          data between the request that first returned it and the one before.
//   lines: the transfer of a ~24-byte line (2.1 ms); nothing is known of the board's own delay.
//   auto:  as tlv (what the probe picks on a PANS module).
double default_latency_ms(Mode mode, int baud, double poll_hz);

}  // namespace uavloc::uwb
