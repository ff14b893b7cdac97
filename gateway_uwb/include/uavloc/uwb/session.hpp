#pragma once
// Sessions: the protocol spoken over an open device descriptor, one object per connection.
//
// A Session gets every chunk read from the device (with its arrival time) and a periodic tick; it
// writes its own commands to the descriptor, turns lines into Epochs through the parser of its
// format and hands them to the EpochSink with the arrival time of the line's last byte. Modes plug
// in here (make_session): `shell` (PANS shell streaming, the handshake below) and `lines` (a
// passive line stream, no handshake). Binary TLV mode and auto-probing are later additions of the
// same interface.
//
// ShellSession states:
//   kIdle --start()--> kHandshake: sent "\r\r" (PANS enters its shell on two CRs within a second;
//       if it was already in the shell, or streaming, the CRs stop the stream and print prompts)
//   kHandshake --"dwm> " seen--> kStreaming: sent "<command>\r" (lec); lines before the prompt are
//       dropped (banner)
//   kHandshake --handshake_timeout without prompt--> kHandshake: "\r\r" again (handshake_retries)
//   kStreaming --stream_idle_timeout without a byte--> kHandshake (stream_restarts): a rebooted
//       module is back in TLV mode and silent; re-entering the shell is harmless otherwise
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

#include "uavloc/uwb/line_assembler.hpp"
#include "uavloc/uwb/parsers.hpp"
#include "uavloc/uwb/rate_limiter.hpp"

namespace uavloc::uwb {

enum class Mode : uint8_t { kShell, kLines };
std::string_view to_string(Mode m);  // "shell", "lines"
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

  uint64_t parse_errors(ParseError e) const { return parse[static_cast<size_t>(e)].load(); }
  // Calls fn for every counter, named as in ServiceHealth: "bytes", ..., "parse_truncated", ...
  void for_each(const std::function<void(const std::string& name, uint64_t value)>& fn) const;
};

using EpochSink = std::function<void(const Epoch& epoch, int64_t arrival_ns)>;

struct SessionOptions {
  Format format = Format::kLec;  // shell: the streaming command (lec, les, lep); lines: the parser
  ParseLimits limits;
  size_t max_line_bytes = LineAssembler::kDefaultMaxLineBytes;
  std::chrono::milliseconds handshake_timeout{2000};
  std::chrono::milliseconds stream_idle_timeout{5000};  // 0: never restart
  std::chrono::milliseconds error_log_period{1000};     // at most one log per error kind per period
};

// Parses complete lines of one format: counts, logs parse errors at a bounded rate (with the
// count since the last report), delivers every recognised record to the sink.
class LineHandler {
 public:
  LineHandler(const SessionOptions& opt, StreamStats& stats, EpochSink sink);
  void handle(std::string_view line, int64_t arrival_ns);

 private:
  Format format_;
  ParseLimits limits_;
  StreamStats& stats_;
  EpochSink sink_;
  RateLimiter log_limiter_;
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

std::unique_ptr<Session> make_session(Mode mode, int fd, const SessionOptions& opt,
                                      StreamStats& stats, EpochSink sink);

}  // namespace uavloc::uwb
