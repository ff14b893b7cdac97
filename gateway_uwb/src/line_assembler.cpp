#include "uavloc/uwb/line_assembler.hpp"

namespace uavloc::uwb {

std::string_view strip_prompt(std::string_view line) {
  while (line.substr(0, LineAssembler::kPrompt.size()) == LineAssembler::kPrompt) {
    line.remove_prefix(LineAssembler::kPrompt.size());
  }
  if (line == "dwm>") return {};
  return line;
}

LineAssembler::LineAssembler(size_t max_line_bytes) : max_(max_line_bytes) {
  buf_.reserve(max_);
}

void LineAssembler::feed(std::string_view chunk, const LineFn& on_line) {
  for (const char c : chunk) {
    if (c == '\n') {
      if (discarding_) {
        discarding_ = false;
      } else {
        on_line(strip_prompt(buf_));
      }
      buf_.clear();
    } else if (c == '\r' || discarding_) {
      continue;
    } else if (buf_.size() >= max_) {
      discarding_ = true;
      ++overlong_;
      buf_.clear();
    } else {
      buf_.push_back(c);
    }
  }
}

void LineAssembler::reset() {
  buf_.clear();
  discarding_ = false;
}

}  // namespace uavloc::uwb
