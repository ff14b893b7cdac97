#pragma once
// Byte-stream -> MAVLink frames, v1 and v2 mixed, with the generated library's framing
// (mavlink_frame_char_buffer with our own buffers: no global channel state, one decoder per link).
//
// Guarantees: never crashes on any input; frames with a bad CRC (which includes unknown message
// ids, whose CRC_EXTRA is unknown), and bytes between frames are counted and skipped. No good
// frame is lost behind garbage: a false start (a start byte in garbage, whose length field then
// swallows the frames after it, found out by a bad CRC or a header error) is re-scanned from the
// byte after it, as pymavlink does; on a datagram link (feed_datagram: UDP) every datagram starts
// a fresh parse, since a frame never spans datagrams there. With a Signing (signing.hpp) every signed frame is
// verified and frames failing it are counted by reason, passed to the reject handler and not to
// the frame handler; unsigned frames are accepted and counted, or rejected when the Signing
// requires signatures. Without one, signatures are ignored (signed frames are accepted unchecked).
// Not thread-safe (one link, one thread).
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <unordered_map>
#include <vector>

#include "uavloc/mavlink/mavlink.hpp"
#include "uavloc/mavlink/signing.hpp"

namespace uavloc::mav {

struct DecoderStats {
  uint64_t bytes = 0;
  uint64_t frames = 0;      // good frames (accepted: signed ones verified)
  uint64_t frames_v1 = 0;
  uint64_t frames_v2 = 0;
  uint64_t crc_errors = 0;  // bad CRC or unknown message id
  uint64_t dropped = 0;     // frames lost according to the sender's sequence numbers
  uint64_t resyncs = 0;     // false starts re-scanned from the byte after them
  uint64_t truncated = 0;   // datagrams that ended inside a frame
  // Signing (all 0 without a Signing but signed_frames, which counts signed frames accepted).
  uint64_t signed_frames = 0;
  uint64_t unsigned_accepted = 0;   // with a key but not requiring signatures
  uint64_t unsigned_rejected = 0;   // requiring signatures
  uint64_t bad_signature = 0;       // wrong key, or a frame altered after signing
  uint64_t replayed = 0;            // timestamp not newer than its stream's last accepted one
  uint64_t stale_timestamp = 0;     // a new stream more than 1 minute behind our signing clock
  uint64_t too_many_streams = 0;
  uint64_t signature_errors = 0;    // every frame rejected on signing grounds (the five above)
};

class FrameDecoder {
 public:
  using Handler = std::function<void(const mavlink_message_t&)>;
  using RejectHandler = std::function<void(SigningReject, const mavlink_message_t&)>;

  FrameDecoder() = default;
  // Verifies with `signing` (shared with whatever signs our outgoing frames: one signing clock).
  explicit FrameDecoder(std::shared_ptr<Signing> signing);

  // A byte stream (serial, TCP): frames may span calls.
  void feed(const uint8_t* data, size_t n, const Handler& on_frame, const RejectHandler& on_reject = {});
  // One datagram (UDP): a frame left incomplete at its end is garbage; the next one starts afresh.
  void feed_datagram(const uint8_t* data, size_t n, const Handler& on_frame, const RejectHandler& on_reject = {});
  const DecoderStats& stats() const { return stats_; }

 private:
  void on_signing_reject(const mavlink_message_t& msg, const RejectHandler& on_reject);
  void parse(uint8_t c, const Handler& on_frame, const RejectHandler& on_reject);
  void on_good_frame(const mavlink_message_t& msg, const Handler& on_frame);
  bool idle() const { return status_.parse_state <= MAVLINK_PARSE_STATE_IDLE; }
  void reset_parser();
  // The bytes of the frame being parsed, from its start byte: re-scanned after a false start.
  std::vector<uint8_t> pending_;

  mavlink_message_t rx_{};
  mavlink_status_t status_{};
  std::shared_ptr<Signing> signing_;  // heap-held: status_ points into it, so the decoder may move
  DecoderStats stats_;
  std::unordered_map<uint16_t, uint8_t> last_seq_;  // per (sysid, compid)
};

}  // namespace uavloc::mav
