#pragma once
// MAVLink 2 message signing (https://mavlink.io/en/guide/message_signing.html) with the generated
// library's own implementation (mavlink_helpers.h: mavlink_sign_packet, mavlink_signature_check):
// a 6-byte signature = the first 48 bits of SHA-256(secret key + header + payload + CRC + link id +
// 48-bit timestamp), the timestamp in 10 us units since 2015-01-01T00:00:00Z.
//
// A Signing is one link's signing state: the secret key, our link id, our signing clock, and the
// last accepted timestamp of every incoming (sysid, compid, link id) stream. Attached to a
// mavlink_status_t it signs what is packed with that status (mavlink_msg_*_pack_status) and, on the
// receive side (FrameDecoder), verifies every signed frame:
// - the signature must match the key (else kBadSignature);
// - a stream's timestamp must increase: a frame not newer than the last accepted one of its stream
//   is a replay (kReplay);
// - a stream's first frame may not be more than 1 minute behind our signing clock (kStaleTimestamp);
// - more than MAVLINK_MAX_SIGNING_STREAMS (16) streams: the new one is rejected (kTooManyStreams).
// Unsigned frames (MAVLink 1 included) are accepted unless require_signed (kUnsigned).
//
// The signing clock is max(the UTC given to advance_clock, the newest accepted timestamp, our last
// sent timestamp + 1): it never goes back, so what we sign is never a replay to the receiver.
// Not copyable or movable (statuses point into it); not thread-safe (one link, one thread).
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "uavloc/mavlink/mavlink.hpp"

namespace uavloc::mav {

using SigningKey = std::array<uint8_t, 32>;

// The secret key from a file's contents: exactly 32 raw bytes, or 64 hex digits (surrounding
// whitespace ignored, so `openssl rand -hex 32 > key` works). A MAVProxy/QGC passphrase is their
// SHA-256: `printf %s 'PASSPHRASE' | sha256sum | cut -c1-64 > key`. Throws std::invalid_argument
// saying what is wrong (never echoing the contents).
SigningKey parse_signing_key(std::string_view contents);
// parse_signing_key of a file; std::runtime_error naming the file when unreadable or malformed.
SigningKey load_signing_key(const std::string& path);

// The signing timestamp of a UTC time: 10 us units since 2015-01-01T00:00:00Z (0 before then).
uint64_t signing_timestamp(int64_t unix_ns);

// Why the decoder rejected a frame on signing grounds.
enum class SigningReject { kUnsigned, kBadSignature, kReplay, kStaleTimestamp, kTooManyStreams };
const char* to_string(SigningReject r);

class Signing {
 public:
  Signing(const SigningKey& key, uint8_t link_id, bool require_signed, int64_t unix_ns_now);
  Signing(const Signing&) = delete;
  Signing& operator=(const Signing&) = delete;

  // Moves the signing clock up to this UTC (never back).
  void advance_clock(int64_t unix_ns);
  uint64_t timestamp() const { return state_.timestamp; }
  uint8_t link_id() const { return state_.link_id; }
  bool require_signed() const { return state_.accept_unsigned_callback == nullptr; }

  // Makes `status` sign what is packed with it and verify what is parsed with it.
  void attach(mavlink_status_t& status);

  // For the decoder: reset before each byte; after a rejected frame, why (NONE: it was unsigned).
  mavlink_signing_t& state() { return state_; }

 private:
  mavlink_signing_t state_{};
  mavlink_signing_streams_t streams_{};
};

}  // namespace uavloc::mav
