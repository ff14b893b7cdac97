#pragma once
// Turns an arbitrary byte stream (chunks of any size, one byte at a time included) into lines.
//
// Guarantees: lines are split on '\n'; every '\r' is removed (PANS ends lines with "\r\n" and its
// shell echoes "\r"); any number of leading "dwm> " prompts is dropped (the first line streamed
// after a shell command follows the prompt), and a line that is only the prompt becomes empty.
// A line longer than max_line_bytes is discarded up to its '\n' and counted in overlong(); memory
// stays bounded whatever the input. Not thread-safe (one reader thread).
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

namespace uavloc::uwb {

class LineAssembler {
 public:
  using LineFn = std::function<void(std::string_view line)>;
  static constexpr size_t kDefaultMaxLineBytes = 1024;
  static constexpr std::string_view kPrompt = "dwm> ";

  explicit LineAssembler(size_t max_line_bytes = kDefaultMaxLineBytes);

  // Feeds a chunk; calls on_line (synchronously) for every line it completes.
  void feed(std::string_view chunk, const LineFn& on_line);

  // The incomplete line held so far ('\r' already removed, prompt not yet stripped).
  std::string_view partial() const { return buf_; }
  uint64_t overlong() const { return overlong_; }
  void reset();

 private:
  size_t max_;
  std::string buf_;
  bool discarding_ = false;
  uint64_t overlong_ = 0;
};

// The line without its leading prompt(s), as LineAssembler yields it.
std::string_view strip_prompt(std::string_view line);

}  // namespace uavloc::uwb
