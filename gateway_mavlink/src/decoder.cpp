#include "uavloc/mavlink/decoder.hpp"

namespace uavloc::mav {

FrameDecoder::FrameDecoder(std::shared_ptr<Signing> signing) : signing_(std::move(signing)) {
  if (signing_) signing_->attach(status_);
}

void FrameDecoder::feed(const uint8_t* data, size_t n, const Handler& on_frame, const RejectHandler& on_reject) {
  stats_.bytes += n;
  for (size_t i = 0; i < n; ++i) parse(data[i], on_frame, on_reject);
}

void FrameDecoder::feed_datagram(const uint8_t* data, size_t n, const Handler& on_frame,
                                 const RejectHandler& on_reject) {
  reset_parser();
  feed(data, n, on_frame, on_reject);
  // A frame cut by the datagram's end will never complete: look inside it, then start afresh.
  while (!idle()) {
    ++stats_.truncated;
    std::vector<uint8_t> rest(pending_.begin() + (pending_.empty() ? 0 : 1), pending_.end());
    reset_parser();
    for (const uint8_t c : rest) parse(c, on_frame, on_reject);
  }
  reset_parser();
}

void FrameDecoder::reset_parser() {
  status_.parse_state = MAVLINK_PARSE_STATE_IDLE;
  status_.msg_received = MAVLINK_FRAMING_INCOMPLETE;
  pending_.clear();
}

void FrameDecoder::parse(uint8_t c, const Handler& on_frame, const RejectHandler& on_reject) {
  // NONE until a signature is checked on this byte: afterwards it tells an unsigned frame
  // (still NONE) from a signed one that failed, and why (signing.cpp's accept_unsigned too).
  if (signing_) signing_->state().last_status = MAVLINK_SIGNING_STATUS_NONE;
  const bool was_idle = idle();
  mavlink_message_t msg;
  mavlink_status_t st;
  const uint8_t r = mavlink_frame_char_buffer(&rx_, &status_, c, &msg, &st);
  if (!was_idle || !idle() || r != MAVLINK_FRAMING_INCOMPLETE) pending_.push_back(c);
  if (r == MAVLINK_FRAMING_OK) {
    pending_.clear();
    on_good_frame(msg, on_frame);
    return;
  }
  if (r == MAVLINK_FRAMING_BAD_SIGNATURE) {  // a whole frame, refused on signing grounds
    pending_.clear();
    on_signing_reject(msg, on_reject);
    return;
  }
  if (r == MAVLINK_FRAMING_BAD_CRC) ++stats_.crc_errors;
  // Back to idle without a frame (a bad CRC, or a header the parser refused): a false start.
  // Whatever followed its start byte may hold good frames: parse it again from there.
  if (!was_idle && idle() && !pending_.empty()) {
    ++stats_.resyncs;
    std::vector<uint8_t> rest(pending_.begin() + 1, pending_.end());
    reset_parser();
    for (const uint8_t b : rest) parse(b, on_frame, on_reject);
  } else if (idle()) {
    pending_.clear();
  }
}

void FrameDecoder::on_good_frame(const mavlink_message_t& msg, const Handler& on_frame) {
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
