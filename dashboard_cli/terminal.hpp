#pragma once
// The terminal side of the live view (executable only; the frames come from live.hpp): raw-ish
// input mode, the alternate screen, frame drawing, size and resize (SIGWINCH).
//
// Terminal puts the screen in the alternate buffer and hides the cursor; when the input is a
// terminal it turns off canonical mode and echo (ISIG stays on, so Ctrl-C still reaches the whole
// process group as SIGINT). The destructor restores everything; it never throws. One instance at
// a time; used from one thread.
#include <termios.h>

#include <cstddef>
#include <string>
#include <vector>

namespace uavloc::dashboard {

class Terminal {
 public:
  Terminal(int in_fd, int out_fd);
  ~Terminal();
  Terminal(const Terminal&) = delete;
  Terminal& operator=(const Terminal&) = delete;

  // Columns and rows of the output terminal (80x24 when unknown).
  void size(size_t& width, size_t& height) const;
  // Keys typed since the last call (non-blocking; empty when the input is not a terminal).
  std::string read_keys();
  // Draws a frame over the previous one; clear first wipes the screen (after a resize).
  void draw(const std::vector<std::string>& lines, bool clear);
  // Whether a SIGWINCH arrived since the last call.
  static bool take_resized();

 private:
  void write_all(const std::string& s);
  int in_fd_;
  int out_fd_;
  bool raw_ = false;
  termios saved_{};
};

// Colour is used when out_fd is a terminal, NO_COLOR is unset or empty (https://no-color.org) and
// TERM names a terminal that is not "dumb".
bool colour_supported(int out_fd);

}  // namespace uavloc::dashboard
