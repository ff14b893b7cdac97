#include "uwb_tag.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace uavloc::sim {

namespace {

constexpr std::string_view kBanner =
    "DWM1001 TWR Real Time Location System\r\n"
    "\r\n"
    "Copyright :  2016-2019 LEAPS and Decawave\r\n"
    "License   :  Please visit https://decawave.com/dwm1001_license\r\n"
    "Compiled  :  Mar 12 2019 14:48:54\r\n"
    "\r\n"
    "Help      :  ? or help\r\n"
    "\r\n";

constexpr std::string_view kHelp =
    "Usage: <command> [arg0] [arg1]\r\n"
    "Supported commands (simulated):\r\n"
    "lec: Show meas. and pos. in CSV\r\n"
    "quit: Quit shell, back to TLV mode\r\n"
    "?, help: This help\r\n";

[[noreturn]] void fail(const std::string& what) {
  throw std::runtime_error("ShellTag: " + what + ": " + std::strerror(errno));
}

std::string read_link(const std::string& path) {
  char buf[4096];
  const ssize_t n = ::readlink(path.c_str(), buf, sizeof buf - 1);
  return n < 0 ? std::string() : std::string(buf, static_cast<size_t>(n));
}

}  // namespace

std::optional<TagInterface> parse_tag_interface(std::string_view name) {
  if (name == "auto") return TagInterface::kAuto;
  if (name == "tlv") return TagInterface::kTlv;
  if (name == "shell") return TagInterface::kShell;
  return std::nullopt;
}

namespace {
void put_le(std::string& out, uint32_t v, int bytes) {
  for (int k = 0; k < bytes; ++k) out.push_back(static_cast<char>((v >> (8 * k)) & 0xFF));
}
}  // namespace

std::string format_loc_get(const std::vector<AnchorRange>& ranges) {
  const size_t n = std::min(ranges.size(), kMaxAnchorsPerEpoch);
  std::string out("\x40\x01\x00\x41\x0D", 5);
  out.append(13, '\0');  // position (0, 0, 0) mm, quality 0: the tag has no estimate
  out.push_back(0x49);
  out.push_back(static_cast<char>(1 + 20 * n));
  out.push_back(static_cast<char>(n));
  for (size_t i = 0; i < n; ++i) {
    put_le(out, ranges[i].address, 2);
    const double mm = std::round(std::max(0.0, ranges[i].distance_m) * 1000.0);
    put_le(out, static_cast<uint32_t>(std::min(mm, 4.0e9)), 4);
    out.push_back(100);      // quality
    out.append(13, '\0');  // anchor position unknown to the tag
  }
  return out;
}

std::string format_lec(const std::vector<AnchorRange>& ranges) {
  const size_t n = std::min(ranges.size(), kMaxAnchorsPerEpoch);
  std::string out = "DIST," + std::to_string(n);
  char buf[96];
  for (size_t i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, ",AN%zu,%04X,0.00,0.00,0.00,%.2f", i,
                  static_cast<unsigned>(ranges[i].address), ranges[i].distance_m);
    out += buf;
  }
  out += "\r\n";
  return out;
}

ShellTag::ShellTag(std::string link_path, TagInterface expect)
    : link_path_(std::move(link_path)), expect_(expect) {
  master_ = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (master_ < 0) fail("posix_openpt");
  try {
    if (::grantpt(master_) != 0) fail("grantpt");
    if (::unlockpt(master_) != 0) fail("unlockpt");
    char name[256];
    if (::ptsname_r(master_, name, sizeof name) != 0) fail("ptsname_r");
    slave_path_ = name;
    ::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
    ::fcntl(master_, F_SETFD, FD_CLOEXEC);

    slave_ = ::open(slave_path_.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (slave_ < 0) fail("open " + slave_path_);
    termios tio{};
    if (::tcgetattr(slave_, &tio) != 0) fail("tcgetattr " + slave_path_);
    ::cfmakeraw(&tio);
    if (::tcsetattr(slave_, TCSANOW, &tio) != 0) fail("tcsetattr " + slave_path_);

    struct stat st {};
    if (::lstat(link_path_.c_str(), &st) == 0) {
      if (!S_ISLNK(st.st_mode)) {
        errno = EEXIST;
        fail(link_path_ + " exists and is not a symlink; refusing to replace it");
      }
      if (::unlink(link_path_.c_str()) != 0) fail("removing the stale link " + link_path_);
    }
    if (::symlink(slave_path_.c_str(), link_path_.c_str()) != 0) fail("symlink " + link_path_);
  } catch (...) {
    if (slave_ >= 0) ::close(slave_);
    ::close(master_);
    throw;
  }
}

ShellTag::~ShellTag() {
  if (read_link(link_path_) == slave_path_) ::unlink(link_path_.c_str());
  ::close(slave_);
  ::close(master_);
}

void ShellTag::poll_input() {
  char buf[512];
  for (;;) {
    const ssize_t n = ::read(master_, buf, sizeof buf);
    if (n > 0) {
      for (ssize_t i = 0; i < n; ++i) on_byte(buf[i]);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    break;  // EAGAIN: nothing more
  }
  flush();
}

bool ShellTag::tlv_polled() const {
  const int64_t t = last_poll_ns_.load();
  if (t == 0) return false;
  const int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::steady_clock::now().time_since_epoch())
                          .count();
  return now - t <= 1'000'000'000;
}

bool ShellTag::streaming() const {
  switch (expect_) {
    case TagInterface::kShell: return lec_streaming();
    case TagInterface::kTlv: return tlv_polled() && !in_shell();
    case TagInterface::kAuto: return lec_streaming() || (tlv_polled() && !in_shell());
  }
  return false;
}

void ShellTag::reset() {
  mode_ = Mode::kTlv;
  line_.clear();
  tlv_frame_.clear();
  cr_pending_ = false;
  latest_.clear();
  last_poll_ns_ = 0;
}

void ShellTag::inject(std::string_view bytes) { write_out(bytes); }

void ShellTag::on_tlv_byte(char c) {
  const auto now = std::chrono::steady_clock::now();
  if (!tlv_frame_.empty() && now - tlv_frame_start_ > std::chrono::milliseconds(500)) tlv_frame_.clear();
  if (tlv_frame_.empty()) {
    // PANS switches to the shell on two CRs within a second (outside a TLV frame).
    if (c == '\r') {
      if (cr_pending_ && now - last_cr_ <= std::chrono::seconds(1)) {
        cr_pending_ = false;
        line_.clear();
        mode_ = Mode::kShell;
        write_out(kBanner);
        write_out(kPrompt);
      } else {
        cr_pending_ = true;
        last_cr_ = now;
      }
      return;
    }
    cr_pending_ = false;
    tlv_frame_start_ = now;
  }
  tlv_frame_.push_back(c);
  if (tlv_frame_.size() >= 2 && tlv_frame_.size() == size_t{2} + static_cast<uint8_t>(tlv_frame_[1])) {
    const std::string frame = std::move(tlv_frame_);
    tlv_frame_.clear();
    run_tlv(static_cast<uint8_t>(frame[0]), std::string_view(frame).substr(2));
  }
}

void ShellTag::run_tlv(uint8_t type, std::string_view value) {
  if (type == 0x0C && value.empty()) {  // dwm_loc_get
    ++tlv_requests_;
    last_poll_ns_ = std::chrono::duration_cast<std::chrono::nanoseconds>(
                        std::chrono::steady_clock::now().time_since_epoch())
                        .count();
    write_out(format_loc_get(latest_));
  } else if (type == 0x02 && value.empty()) {  // dwm_pos_get
    write_out(std::string("\x40\x01\x00\x41\x0D", 5) + std::string(13, '\0'));
  } else {
    write_out(std::string("\x40\x01\x01", 3));  // unknown command or broken TLV
  }
}

void ShellTag::emit_epoch(const std::vector<AnchorRange>& ranges) {
  latest_.assign(ranges.begin(), ranges.begin() + static_cast<long>(std::min(ranges.size(), kMaxAnchorsPerEpoch)));
  if (!lec_streaming()) return;
  if (write_out(format_lec(ranges))) {
    ++lines_written_;
  } else {
    ++lines_dropped_;
  }
}

void ShellTag::on_byte(char c) {
  switch (mode_.load()) {
    case Mode::kTlv:
      on_tlv_byte(c);
      return;
    case Mode::kShell:
      if (c == '\r') {
        write_out("\r\n");
        const std::string cmd = line_;
        line_.clear();
        run_command(cmd);
      } else if (c == '\b' || c == 0x7F) {
        if (!line_.empty()) {
          line_.pop_back();
          write_out("\b \b");
        }
      } else if (c >= 0x20 && c < 0x7F && line_.size() < 80) {
        line_.push_back(c);
        write_out(std::string_view(&c, 1));
      }
      return;
    case Mode::kStreaming:
      if (c == '\r') {  // Enter (or the same command again) stops the stream
        line_.clear();
        mode_ = Mode::kShell;
        write_out(kPrompt);
      } else if (c >= 0x20 && c < 0x7F && line_.size() < 80) {
        line_.push_back(c);
      }
      return;
  }
}

void ShellTag::run_command(const std::string& cmd) {
  if (cmd.empty()) {
    write_out(kPrompt);
  } else if (cmd == "lec") {
    mode_ = Mode::kStreaming;
    write_out(kPrompt);
  } else if (cmd == "quit") {
    mode_ = Mode::kTlv;
    cr_pending_ = false;
    tlv_frame_.clear();
  } else if (cmd == "?" || cmd == "help") {
    write_out(kHelp);
    write_out(kPrompt);
  } else {
    write_out("error: unknown command '" + cmd + "' (simulated tag)\r\n");
    write_out(kPrompt);
  }
}

bool ShellTag::write_out(std::string_view s) {
  if (out_.size() + s.size() > kMaxQueuedBytes) return false;
  out_.append(s);
  flush();
  return true;
}

void ShellTag::flush() {
  while (!out_.empty()) {
    const ssize_t n = ::write(master_, out_.data(), out_.size());
    if (n > 0) {
      out_.erase(0, static_cast<size_t>(n));
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      return;  // EAGAIN: the pty is full; the rest goes out on a later call
    }
  }
}

}  // namespace uavloc::sim
