#include "uavloc/mavlink/decoder.hpp"

namespace uavloc::mav {

FrameDecoder::FrameDecoder(std::shared_ptr<Signing> signing) : signing_(std::move(signing)) {
  if (signing_) signing_->attach(status_);
}

void FrameDecoder::feed(const uint8_t* data, size_t n, const Handler& on_frame, const RejectHandler& on_reject) {
  stats_.bytes += n;
  for (size_t i = 0; i < n; ++i) {
    // NONE until a signature is checked on this byte: afterwards it tells an unsigned frame
    // (still NONE) from a signed one that failed, and why (signing.cpp's accept_unsigned too).
    if (signing_) signing_->state().last_status = MAVLINK_SIGNING_STATUS_NONE;
    mavlink_message_t msg;
    mavlink_status_t st;
    const uint8_t r = mavlink_frame_char_buffer(&rx_, &status_, data[i], &msg, &st);
    if (r == MAVLINK_FRAMING_OK) {
      ++stats_.frames;
      ++(msg.magic == MAVLINK_STX_MAVLINK1 ? stats_.frames_v1 : stats_.frames_v2);
      if (msg.incompat_flags & MAVLINK_IFLAG_SIGNED) {
        ++stats_.signed_frames;
      } else if (signing_) {
        ++stats_.unsigned_accepted;
      }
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
      on_signing_reject(msg, on_reject);
    }
  }
}

void FrameDecoder::on_signing_reject(const mavlink_message_t& msg, const RejectHandler& on_reject) {
  ++stats_.signature_errors;
  SigningReject why = SigningReject::kBadSignature;
  switch (signing_ ? signing_->state().last_status : MAVLINK_SIGNING_STATUS_BAD_SIGNATURE) {
    case MAVLINK_SIGNING_STATUS_NONE: why = SigningReject::kUnsigned; break;
    case MAVLINK_SIGNING_STATUS_REPLAY: why = SigningReject::kReplay; break;
    case MAVLINK_SIGNING_STATUS_OLD_TIMESTAMP: why = SigningReject::kStaleTimestamp; break;
    case MAVLINK_SIGNING_STATUS_TOO_MANY_STREAMS: why = SigningReject::kTooManyStreams; break;
    default: why = SigningReject::kBadSignature; break;
  }
  switch (why) {
    case SigningReject::kUnsigned: ++stats_.unsigned_rejected; break;
    case SigningReject::kBadSignature: ++stats_.bad_signature; break;
    case SigningReject::kReplay: ++stats_.replayed; break;
    case SigningReject::kStaleTimestamp: ++stats_.stale_timestamp; break;
    case SigningReject::kTooManyStreams: ++stats_.too_many_streams; break;
  }
  if (on_reject) on_reject(why, msg);
}

}  // namespace uavloc::mav
