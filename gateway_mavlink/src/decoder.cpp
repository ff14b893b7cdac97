#include "uavloc/mavlink/decoder.hpp"

namespace uavloc::mav {

void FrameDecoder::feed(const uint8_t* data, size_t n, const Handler& on_frame) {
  stats_.bytes += n;
  for (size_t i = 0; i < n; ++i) {
    mavlink_message_t msg;
    mavlink_status_t st;
    const uint8_t r = mavlink_frame_char_buffer(&rx_, &status_, data[i], &msg, &st);
    if (r == MAVLINK_FRAMING_OK) {
      ++stats_.frames;
      ++(msg.magic == MAVLINK_STX_MAVLINK1 ? stats_.frames_v1 : stats_.frames_v2);
      const uint16_t source = static_cast<uint16_t>(msg.sysid << 8 | msg.compid);
      if (auto it = last_seq_.find(source); it != last_seq_.end()) {
        const uint8_t gap = static_cast<uint8_t>(msg.seq - it->second - 1);
        if (gap < 128) stats_.dropped += gap;  // larger: reordering or a restart, not loss
        it->second = msg.seq;
      } else {
        last_seq_.emplace(source, msg.seq);
      }
      on_frame(msg);
    } else if (r == MAVLINK_FRAMING_BAD_CRC) {
      ++stats_.crc_errors;
    } else if (r == MAVLINK_FRAMING_BAD_SIGNATURE) {
      ++stats_.signature_errors;
    }
  }
}

}  // namespace uavloc::mav
