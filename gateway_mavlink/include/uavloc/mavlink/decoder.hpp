#pragma once
// Byte-stream -> MAVLink frames, v1 and v2 mixed, with the generated library's framing
// (mavlink_frame_char_buffer with our own buffers: no global channel state, one decoder per link).
//
// Guarantees: never crashes on any input; frames with a bad CRC (which includes unknown message
// ids, whose CRC_EXTRA is unknown), bad signatures, and bytes between frames are counted and
// skipped; parsing resynchronises at the next start byte. Not thread-safe (one link, one thread).
#include <cstddef>
#include <cstdint>
#include <functional>
#include <unordered_map>

#include "uavloc/mavlink/mavlink.hpp"

namespace uavloc::mav {

struct DecoderStats {
  uint64_t bytes = 0;
  uint64_t frames = 0;      // good frames
  uint64_t frames_v1 = 0;
  uint64_t frames_v2 = 0;
  uint64_t crc_errors = 0;  // bad CRC or unknown message id
  uint64_t signature_errors = 0;
  uint64_t dropped = 0;     // frames lost according to the sender's sequence numbers
};

class FrameDecoder {
 public:
  using Handler = std::function<void(const mavlink_message_t&)>;
  void feed(const uint8_t* data, size_t n, const Handler& on_frame);
  const DecoderStats& stats() const { return stats_; }

 private:
  mavlink_message_t rx_{};
  mavlink_status_t status_{};
  DecoderStats stats_;
  std::unordered_map<uint16_t, uint8_t> last_seq_;  // per (sysid, compid)
};

}  // namespace uavloc::mav
