#include "uavloc/uwb/session.hpp"

#include <spdlog/spdlog.h>

#include "uavloc/uwb/serial_port.hpp"

namespace uavloc::uwb {

namespace {

// The line as a short printable excerpt for logs.
std::string printable(std::string_view line, size_t max = 120) {
  std::string out;
  for (const char c : line.substr(0, max)) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7F) {
      out.push_back(c);
    } else {
      static constexpr char kHex[] = "0123456789ABCDEF";
      out += "\\x";
      out.push_back(kHex[u >> 4]);
      out.push_back(kHex[u & 0xF]);
    }
  }
  if (line.size() > max) out += "...";
  return out;
}

int64_t ms_to_ns(std::chrono::milliseconds ms) { return static_cast<int64_t>(ms.count()) * 1'000'000; }

}  // namespace

std::string_view to_string(Mode m) {
  switch (m) {
    case Mode::kShell: return "shell";
    case Mode::kLines: return "lines";
  }
  return "?";
}

std::optional<Mode> parse_mode(std::string_view name) {
  for (Mode m : {Mode::kShell, Mode::kLines}) {
    if (to_string(m) == name) return m;
  }
  return std::nullopt;
}

void StreamStats::for_each(
    const std::function<void(const std::string& name, uint64_t value)>& fn) const {
  fn("bytes", bytes);
  fn("lines", lines);
  fn("overlong_lines", overlong_lines);
  fn("epochs", epochs);
  fn("ranges", ranges);
  fn("rejected", rejected);
  for (size_t k = 0; k < kParseErrorCount; ++k) {
    fn("parse_" + std::string(to_string(static_cast<ParseError>(k))), parse[k]);
  }
  fn("handshakes", handshakes);
  fn("handshake_retries", handshake_retries);
  fn("stream_restarts", stream_restarts);
  fn("open_failures", open_failures);
  fn("disconnects", disconnects);
  fn("reconnects", reconnects);
}

// --- LineHandler ------------------------------------------------------------------------------

LineHandler::LineHandler(const SessionOptions& opt, StreamStats& stats, EpochSink sink)
    : format_(opt.format),
      limits_(opt.limits),
      stats_(stats),
      sink_(std::move(sink)),
      log_limiter_(ms_to_ns(opt.error_log_period)) {}

void LineHandler::handle(std::string_view line, int64_t arrival_ns) {
  const LineResult r = parse_line(format_, line, limits_);
  for (size_t k = 0; k < kParseErrorCount; ++k) {
    if (r.errors[k] == 0) continue;
    stats_.parse[k] += r.errors[k];
    if (const uint64_t n = log_limiter_.hit(k, arrival_ns)) {
      spdlog::warn("uwb {}: {} line ({} since the last report): \"{}\"", to_string(format_),
                   to_string(static_cast<ParseError>(k)), n, printable(line));
    }
  }
  stats_.rejected += r.rejected;
  if (!r.record) return;
  ++stats_.epochs;
  stats_.ranges += r.epoch.ranges.size();
  if (sink_) sink_(r.epoch, arrival_ns);
}

// --- ShellSession -----------------------------------------------------------------------------

ShellSession::ShellSession(int fd, SessionOptions opt, StreamStats& stats, EpochSink sink)
    : fd_(fd),
      opt_(opt),
      stats_(stats),
      assembler_(opt.max_line_bytes),
      handler_(opt, stats, std::move(sink)),
      command_(to_string(opt.format)) {}

void ShellSession::start(int64_t now_ns) { send_handshake(now_ns); }

void ShellSession::send_handshake(int64_t now_ns) {
  state_ = State::kHandshake;
  prompt_matched_ = 0;
  handshake_sent_ns_ = now_ns;
  if (!write_all(fd_, kEnterShell)) spdlog::warn("uwb: writing the shell handshake failed");
}

void ShellSession::enter_streaming(int64_t now_ns) {
  state_ = State::kStreaming;
  last_byte_ns_ = now_ns;
  ++stats_.handshakes;
  if (!write_all(fd_, command_ + "\r")) {
    spdlog::warn("uwb: writing '{}' failed", command_);
    return;
  }
  spdlog::info("uwb: PANS shell ready, streaming '{}'", command_);
}

size_t ShellSession::find_prompt(std::string_view bytes) {
  constexpr std::string_view p = LineAssembler::kPrompt;  // no proper prefix is also a suffix
  for (size_t k = 0; k < bytes.size(); ++k) {
    if (bytes[k] == p[prompt_matched_]) {
      if (++prompt_matched_ == p.size()) {
        prompt_matched_ = 0;
        return k + 1;
      }
    } else {
      prompt_matched_ = bytes[k] == p[0] ? 1 : 0;
    }
  }
  return std::string_view::npos;
}

void ShellSession::on_bytes(std::string_view bytes, int64_t arrival_ns) {
  stats_.bytes += bytes.size();
  const uint64_t overlong_before = assembler_.overlong();
  if (state_ == State::kHandshake) {
    const size_t end = find_prompt(bytes);
    // Before the prompt: banner, leftovers of an earlier stream; counted, not parsed.
    assembler_.feed(bytes.substr(0, end), [this](std::string_view) { ++stats_.lines; });
    if (end == std::string_view::npos) {
      stats_.overlong_lines += assembler_.overlong() - overlong_before;
      return;
    }
    enter_streaming(arrival_ns);
    bytes.remove_prefix(end);
  }
  if (state_ == State::kStreaming) last_byte_ns_ = arrival_ns;
  if (state_ == State::kStreaming || state_ == State::kStopped) {
    assembler_.feed(bytes, [&](std::string_view line) { on_line(line, arrival_ns); });
  }
  stats_.overlong_lines += assembler_.overlong() - overlong_before;
}

void ShellSession::on_line(std::string_view line, int64_t arrival_ns) {
  ++stats_.lines;
  if (state_ != State::kStreaming) return;
  if (line.empty() || line == command_ || line == "quit") return;  // prompts, echo of our command
  handler_.handle(line, arrival_ns);
}

void ShellSession::on_tick(int64_t now_ns) {
  if (state_ == State::kHandshake && now_ns - handshake_sent_ns_ >= ms_to_ns(opt_.handshake_timeout)) {
    ++stats_.handshake_retries;
    spdlog::debug("uwb: no shell prompt within {} ms, sending the handshake again",
                  opt_.handshake_timeout.count());
    send_handshake(now_ns);
  } else if (state_ == State::kStreaming && opt_.stream_idle_timeout.count() > 0 &&
             now_ns - last_byte_ns_ >= ms_to_ns(opt_.stream_idle_timeout)) {
    ++stats_.stream_restarts;
    spdlog::warn("uwb: nothing received for {} ms while streaming, re-entering the shell",
                 opt_.stream_idle_timeout.count());
    send_handshake(now_ns);
  }
}

void ShellSession::stop() {
  if (state_ == State::kStreaming) {
    // Enter stops the stream; quit returns the module to TLV mode, as it boots.
    const bool ok = write_all(fd_, kStopStream) && write_all(fd_, kQuit);
    if (ok) {
      spdlog::info("uwb: stream stopped, module back in TLV mode");
    } else {
      spdlog::warn("uwb: could not send the stop sequence");
    }
  }
  state_ = State::kStopped;
}

// --- LinesSession -----------------------------------------------------------------------------

LinesSession::LinesSession(SessionOptions opt, StreamStats& stats, EpochSink sink)
    : stats_(stats), assembler_(opt.max_line_bytes), handler_(opt, stats, std::move(sink)) {}

void LinesSession::on_bytes(std::string_view bytes, int64_t arrival_ns) {
  stats_.bytes += bytes.size();
  const uint64_t overlong_before = assembler_.overlong();
  assembler_.feed(bytes, [&](std::string_view line) {
    ++stats_.lines;
    if (!line.empty()) handler_.handle(line, arrival_ns);
  });
  stats_.overlong_lines += assembler_.overlong() - overlong_before;
}

std::unique_ptr<Session> make_session(Mode mode, int fd, const SessionOptions& opt,
                                      StreamStats& stats, EpochSink sink) {
  switch (mode) {
    case Mode::kShell: return std::make_unique<ShellSession>(fd, opt, stats, std::move(sink));
    case Mode::kLines: return std::make_unique<LinesSession>(opt, stats, std::move(sink));
  }
  return nullptr;
}

}  // namespace uavloc::uwb
