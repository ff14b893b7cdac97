#include "uavloc/uwb/session.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdlib>

#include "uavloc/runtime/clock.hpp"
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
    case Mode::kTlv: return "tlv";
    case Mode::kAuto: return "auto";
  }
  return "?";
}

std::optional<Mode> parse_mode(std::string_view name) {
  for (Mode m : {Mode::kShell, Mode::kLines, Mode::kTlv, Mode::kAuto}) {
    if (to_string(m) == name) return m;
  }
  return std::nullopt;
}

void StreamStats::for_each(
    Mode mode, const std::function<void(const std::string& name, uint64_t value)>& fn) const {
  const bool probing = mode == Mode::kAuto && detected.load() == Mode::kAuto;
  if (mode == Mode::kAuto) mode = detected.load();
  const bool text = mode == Mode::kShell || mode == Mode::kLines;
  const bool binary = mode == Mode::kTlv;
  fn("bytes", bytes);
  if (text) {
    fn("lines", lines);
    fn("overlong_lines", overlong_lines);
  }
  fn("epochs", epochs);
  fn("ranges", ranges);
  fn("rejected", rejected);
  for (size_t k = 0; k < kParseErrorCount; ++k) {
    fn("parse_" + std::string(to_string(static_cast<ParseError>(k))), parse[k]);
  }
  if (text) {
    fn("handshakes", handshakes);
    fn("handshake_retries", handshake_retries);
    fn("stream_restarts", stream_restarts);
  }
  fn("open_failures", open_failures);
  fn("disconnects", disconnects);
  fn("reconnects", reconnects);
  fn("gap_ms", gap_ms);
  fn("device_resets", device_resets);
  if (binary || probing || (text && detected.load() == Mode::kShell)) {  // auto's probe: TLV
    fn("tlv_requests", tlv_requests);
    fn("tlv_timeouts", tlv_timeouts);
  }
  if (binary) {
    fn("tlv_repeats", tlv_repeats);
    for (size_t k = 1; k <= tlv::kStatusCount; ++k) {
      fn("tlv_err_" + std::string(tlv::status_name(static_cast<uint8_t>(k))), tlv_status[k]);
    }
  }
  if (!probing) {
    fn("clock_locked", clock_locked);
    const uint64_t locks = clock_locks.load();
    fn("clock_relocks", (locks > 0 ? locks - 1 : 0) + clock_refits.load());
    const uint64_t n = clock_stamps.load();
    fn("clock_corr_us", n > 0 ? clock_abs_corr_us.load() / n : 0);
  }
}

// --- EpochStamper -----------------------------------------------------------------------------

EpochStamper::EpochStamper(const SessionOptions& opt, StreamStats& stats)
    : enabled_(opt.epoch_clock), clock_(opt.clock), stats_(stats) {}

EpochStamper::~EpochStamper() {
  if (was_locked_) stats_.clock_locked = 0;
}

void EpochStamper::reset() {
  if (was_locked_) spdlog::info("uwb epoch clock: stream restarted, re-acquiring the epoch grid");
  clock_.reset();
  relocks_seen_ = clock_.stats().relocks;
  was_locked_ = false;
  stats_.clock_locked = 0;
}

int64_t EpochStamper::stamp(int64_t earliest_ns, int64_t latest_ns, int64_t fallback_ns) {
  if (!enabled_) return fallback_ns;
  const uint64_t locks_before = clock_.stats().locks;
  const EpochStamp s = clock_.update(earliest_ns, latest_ns, fallback_ns);
  const EpochClockStats& st = clock_.stats();
  if (st.locks != locks_before) {
    ++stats_.clock_locks;
    const double ppm = (clock_.period_ns() / clock_.nominal_period_ns() - 1) * 1e6;
    spdlog::info("uwb epoch clock: locked, period {:.4f} ms ({:+.0f} ppm against {:.4f} ms)",
                 clock_.period_ns() * 1e-6, ppm, clock_.nominal_period_ns() * 1e-6);
  }
  if (st.relocks != relocks_seen_) {
    if (s.locked) {
      ++stats_.clock_refits;
      spdlog::info("uwb epoch clock: the epochs moved against the grid; refitted on the recent ones");
    } else {
      spdlog::warn("uwb epoch clock: brackets inconsistent with the grid (a reset or a jump); "
                   "re-acquiring, stamping as without the clock meanwhile");
    }
    relocks_seen_ = st.relocks;
  }
  was_locked_ = s.locked;
  stats_.clock_locked = s.locked ? 1 : 0;
  if (s.locked) {
    ++stats_.clock_stamps;
    stats_.clock_abs_corr_us += static_cast<uint64_t>(std::llabs(s.stamp_ns - fallback_ns) / 1000);
  }
  return s.stamp_ns;
}

// --- LineHandler ------------------------------------------------------------------------------

LineHandler::LineHandler(const SessionOptions& opt, StreamStats& stats, EpochSink sink)
    : format_(opt.format),
      limits_(opt.limits),
      stats_(stats),
      sink_(std::move(sink)),
      log_limiter_(ms_to_ns(opt.error_log_period)),
      stamper_(opt, stats),
      half_period_ns_(static_cast<int64_t>(5e8 / opt.clock.epoch_hz)) {}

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
  // A line arrives after its epoch, by at most half a period when on time.
  const int64_t t = stamper_.stamp(arrival_ns - half_period_ns_, arrival_ns, arrival_ns);
  if (sink_) sink_(r.epoch, t);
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
  if (state_ == State::kStreaming) handler_.reset_clock();  // the stream stops: a new grid after it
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
  // A banner inside this chunk restarted the handshake: the prompt that follows it may be in the
  // same chunk, already consumed by the assembler as a partial line.
  if (state_ == State::kHandshake && assembler_.partial().find(LineAssembler::kPrompt) != std::string_view::npos) {
    assembler_.reset();
    enter_streaming(arrival_ns);
  }
  stats_.overlong_lines += assembler_.overlong() - overlong_before;
}

bool ShellSession::is_boot_banner(std::string_view line) const {
  return line.substr(0, 8) == "DWM1001 ";
}

void ShellSession::on_line(std::string_view line, int64_t arrival_ns) {
  ++stats_.lines;
  if (state_ != State::kStreaming) return;
  if (line.empty() || line == command_ || line == "quit") return;  // prompts, echo of our command
  if (is_boot_banner(line)) {
    ++stats_.device_resets;
    spdlog::warn("uwb: boot banner while streaming: the module was reset; re-entering the shell");
    send_handshake(arrival_ns);
    return;
  }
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

double default_latency_ms(Mode mode, int baud, double poll_hz) {
  const double ms_per_byte = 10.0 * 1000.0 / std::max(baud, 1);
  constexpr double kLeMs = 3.0;               // le_us=3082 in PANS's les output
  constexpr double kLecLineBytes = 150;       // 4 anchors + POS + CRLF
  constexpr double kLocGetRequestBytes = 2;   // 0C 00
  switch (mode) {
    case Mode::kShell: return kLeMs + kLecLineBytes * ms_per_byte;
    case Mode::kLines: return 24 * ms_per_byte;
    case Mode::kTlv:
    case Mode::kAuto:
      // The epoch's age at the poll is taken out by TlvSession's stamping (between two requests);
      // what remains is the location engine and the request's transfer.
      (void)poll_hz;
      return kLeMs + kLocGetRequestBytes * ms_per_byte;
  }
  return 0;
}

// --- TlvSession -------------------------------------------------------------------------------

TlvSession::TlvSession(int fd, SessionOptions opt, StreamStats& stats, EpochSink sink)
    : fd_(fd),
      opt_(opt),
      stats_(stats),
      sink_(std::move(sink)),
      decoder_(opt.limits),
      log_limiter_(ms_to_ns(opt.error_log_period)),
      stamper_(opt, stats) {}

void TlvSession::start(int64_t now_ns) {
  spdlog::info("uwb: TLV mode, polling dwm_loc_get every {} ms", opt_.poll_period.count());
  send_request(now_ns);
}

void TlvSession::send_request(int64_t now_ns) {
  outstanding_ = true;
  prev_sent_ns_ = sent_ns_;
  sent_ns_ = now_ns;
  next_poll_ns_ = now_ns + ms_to_ns(opt_.poll_period);
  ++stats_.tlv_requests;
  if (!write_all(fd_, tlv::kLocGetRequest)) spdlog::warn("uwb: writing dwm_loc_get failed");
}

void TlvSession::account_errors(int64_t now_ns) {
  const auto errs = decoder_.take_errors();
  for (size_t k = 0; k < kParseErrorCount; ++k) {
    if (errs[k] == 0) continue;
    stats_.parse[k] += errs[k];
    if (const uint64_t n = log_limiter_.hit(k, now_ns)) {
      spdlog::warn("uwb tlv: {} frame data ({} since the last report)",
                   to_string(static_cast<ParseError>(k)), n);
    }
  }
}

void TlvSession::on_response(const tlv::Response& r, int64_t arrival_ns) {
  outstanding_ = false;
  answered_ = true;
  consecutive_timeouts_ = 0;
  if (r.status != 0) {
    stats_.count_status(r.status);
    if (const uint64_t n = log_limiter_.hit(kParseErrorCount + r.status, arrival_ns)) {
      spdlog::warn("uwb tlv: dwm_loc_get answered error {} ({}), {} since the last report", r.status,
                   tlv::status_name(r.status), n);
    }
    return;
  }
  const int64_t not_before_ns = answered_sent_ns_;  // that answer did not hold this epoch
  answered_sent_ns_ = sent_ns_;
  if (r.raw_ranges == last_raw_) {
    ++stats_.tlv_repeats;
    return;
  }
  const bool first = last_raw_.empty();
  last_raw_ = r.raw_ranges;
  stats_.rejected += r.rejected;
  ++stats_.epochs;
  stats_.ranges += r.epoch.ranges.size();
  const int64_t fallback = epoch_time_ns(arrival_ns);
  // The first answer's epoch may be of any age: no bracket for the clock.
  const int64_t t =
      first || not_before_ns == 0 ? fallback : stamper_.stamp(not_before_ns, arrival_ns, fallback);
  if (sink_ && !stopped_) sink_(r.epoch, t);
}

// The module answers dwm_loc_get with its latest epoch, which may be up to one epoch old: stamping
// it on arrival puts every range late by that age (at 10 m/s, up to a metre along the track). New
// data in this answer means the epoch completed after the previous request was served and before
// this one was: stamp the middle of that interval. After a gap (timeouts, errors) the interval is
// capped at one poll period.
int64_t TlvSession::epoch_time_ns(int64_t arrival_ns) const {
  const int64_t period = ms_to_ns(opt_.poll_period);
  if (prev_sent_ns_ <= 0 || sent_ns_ - prev_sent_ns_ > 2 * period) {
    return std::min(arrival_ns, sent_ns_ - period / 2);
  }
  return std::min(arrival_ns, prev_sent_ns_ + (sent_ns_ - prev_sent_ns_) / 2);
}

void TlvSession::on_bytes(std::string_view bytes, int64_t arrival_ns) {
  stats_.bytes += bytes.size();
  decoder_.feed(bytes, [&](const tlv::Response& r) { on_response(r, arrival_ns); });
  account_errors(arrival_ns);
  // Shell text: the module is in its shell (left there, or rebooted into it).
  // (A window longer than any lec line: one whole line is always inside it.)
  constexpr size_t kWindow = 512;
  text_tail_.append(bytes.substr(bytes.size() > kWindow ? bytes.size() - kWindow : 0));
  if (text_tail_.size() > kWindow) text_tail_.erase(0, text_tail_.size() - kWindow);
  const bool banner = text_tail_.find("DWM1001 ") != std::string::npos;
  const bool prompt = text_tail_.find(LineAssembler::kPrompt) != std::string::npos ||
                      text_tail_.find("DIST,") != std::string::npos;  // or a lec stream
  if ((banner || prompt) && !stopped_) {
    text_tail_.clear();
    if (banner) {
      ++stats_.device_resets;
      stamper_.reset();
    }
    // Once a second at most: our own "\r" makes an idle shell print one more prompt, and a second
    // "quit" typed into TLV mode would be read as the start of a TLV frame.
    if (last_shell_exit_ns_ == 0 || arrival_ns - last_shell_exit_ns_ >= kNsPerSec) {
      last_shell_exit_ns_ = arrival_ns;
      spdlog::warn("uwb tlv: shell text on the wire{}; sending quit to return to TLV mode",
                   banner ? " (boot banner: the module was reset)" : "");
      if (!write_all(fd_, kShellExit)) spdlog::warn("uwb: writing quit failed");
      outstanding_ = false;  // the request was typed into the shell, no answer will come
      next_poll_ns_ = arrival_ns + ms_to_ns(opt_.response_timeout);
    }
  }
}

void TlvSession::on_tick(int64_t now_ns) {
  if (stopped_) return;
  if (outstanding_ && now_ns - sent_ns_ >= ms_to_ns(opt_.response_timeout)) {
    outstanding_ = false;
    ++stats_.tlv_timeouts;
    ++consecutive_timeouts_;
    decoder_.flush_partial();
    account_errors(now_ns);
    if (const uint64_t n = log_limiter_.hit(kParseErrorCount + 16, now_ns)) {
      spdlog::warn("uwb tlv: no response to dwm_loc_get within {} ms ({} since the last report)",
                   opt_.response_timeout.count(), n);
    }
  }
  if (!outstanding_ && now_ns >= next_poll_ns_) send_request(now_ns);
}

// --- AutoSession ------------------------------------------------------------------------------

AutoSession::AutoSession(int fd, SessionOptions opt, StreamStats& stats, EpochSink sink)
    : fd_(fd), opt_(opt), stats_(stats), sink_(std::move(sink)), probe_(opt.limits) {}

void AutoSession::start(int64_t now_ns) {
  probe_sent_ns_ = now_ns;
  ++stats_.tlv_requests;
  if (!write_all(fd_, tlv::kLocGetRequest)) spdlog::warn("uwb: writing the TLV probe failed");
}

void AutoSession::choose(Mode m, int64_t now_ns) {
  detected_ = m;
  Mode none = Mode::kAuto;
  stats_.detected.compare_exchange_strong(none, m);  // the first detection decides the counter set
  spdlog::info("uwb auto: {}", m == Mode::kTlv ? "the module answered the TLV probe: TLV mode"
                                               : "no TLV answer to the probe: shell mode");
  inner_ = make_session(m, fd_, opt_, stats_, sink_);
  inner_->start(now_ns);
}

void AutoSession::on_bytes(std::string_view bytes, int64_t arrival_ns) {
  if (inner_) {
    inner_->on_bytes(bytes, arrival_ns);
    return;
  }
  stats_.bytes += bytes.size();
  bool answered = false;
  probe_.feed(bytes, [&](const tlv::Response&) { answered = true; });
  if (answered) choose(Mode::kTlv, arrival_ns);
}

void AutoSession::on_tick(int64_t now_ns) {
  if (inner_) {
    inner_->on_tick(now_ns);
  } else if (now_ns - probe_sent_ns_ >= ms_to_ns(opt_.probe_timeout)) {
    ++stats_.tlv_timeouts;
    choose(Mode::kShell, now_ns);
  }
}

void AutoSession::stop() {
  if (inner_) inner_->stop();
}

std::unique_ptr<Session> make_session(Mode mode, int fd, const SessionOptions& opt,
                                      StreamStats& stats, EpochSink sink) {
  switch (mode) {
    case Mode::kShell: return std::make_unique<ShellSession>(fd, opt, stats, std::move(sink));
    case Mode::kLines: return std::make_unique<LinesSession>(opt, stats, std::move(sink));
    case Mode::kTlv: return std::make_unique<TlvSession>(fd, opt, stats, std::move(sink));
    case Mode::kAuto: return std::make_unique<AutoSession>(fd, opt, stats, std::move(sink));
  }
  return nullptr;
}

}  // namespace uavloc::uwb
