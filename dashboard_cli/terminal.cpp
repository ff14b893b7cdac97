#include "terminal.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>

namespace uavloc::dashboard {

namespace {

std::atomic<bool> g_resized{false};

extern "C" void on_winch(int) { g_resized.store(true); }

}  // namespace

Terminal::Terminal(int in_fd, int out_fd) : in_fd_(in_fd), out_fd_(out_fd) {
  struct sigaction sa {};
  sa.sa_handler = on_winch;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  ::sigaction(SIGWINCH, &sa, nullptr);
  if (::isatty(in_fd_) && ::tcgetattr(in_fd_, &saved_) == 0) {
    termios raw = saved_;
    raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    raw_ = ::tcsetattr(in_fd_, TCSANOW, &raw) == 0;
  }
  // Alternate screen, hidden cursor, cleared.
  write_all("\x1b[?1049h\x1b[?25l\x1b[H\x1b[2J");
}

Terminal::~Terminal() {
  write_all("\x1b[0m\x1b[?25h\x1b[?1049l");
  if (raw_) ::tcsetattr(in_fd_, TCSANOW, &saved_);
  struct sigaction sa {};
  sa.sa_handler = SIG_DFL;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGWINCH, &sa, nullptr);
}

void Terminal::size(size_t& width, size_t& height) const {
  winsize ws{};
  if (::ioctl(out_fd_, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0 && ws.ws_row > 0) {
    width = ws.ws_col;
    height = ws.ws_row;
  } else {
    width = 80;
    height = 24;
  }
}

std::string Terminal::read_keys() {
  std::string keys;
  if (!raw_) return keys;
  char buf[64];
  for (;;) {
    const ssize_t n = ::read(in_fd_, buf, sizeof buf);
    if (n > 0) {
      keys.append(buf, static_cast<size_t>(n));
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    break;  // 0: nothing typed (VMIN 0); < 0: error, treated as no input
  }
  return keys;
}

void Terminal::draw(const std::vector<std::string>& lines, bool clear) {
  std::string out = clear ? "\x1b[H\x1b[2J" : "\x1b[H";
  for (size_t i = 0; i < lines.size(); ++i) {
    out += lines[i];
    out += "\x1b[0m\x1b[K";
    if (i + 1 < lines.size()) out += "\r\n";
  }
  out += "\x1b[J";  // whatever the previous, longer frame left below
  write_all(out);
}

bool Terminal::take_resized() { return g_resized.exchange(false); }

void Terminal::write_all(const std::string& s) {
  size_t done = 0;
  while (done < s.size()) {
    const ssize_t n = ::write(out_fd_, s.data() + done, s.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;  // the terminal went away: nothing sensible to do
    done += static_cast<size_t>(n);
  }
}

bool colour_supported(int out_fd) {
  const char* no_colour = std::getenv("NO_COLOR");
  if (no_colour != nullptr && no_colour[0] != '\0') return false;
  const char* term = std::getenv("TERM");
  if (term == nullptr || term[0] == '\0' || std::strcmp(term, "dumb") == 0) return false;
  return ::isatty(out_fd) != 0;
}

}  // namespace uavloc::dashboard
