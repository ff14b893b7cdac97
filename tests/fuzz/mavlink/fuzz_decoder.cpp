// libFuzzer harness for the MAVLink byte-stream decoder and what consumes its frames.
// Input: byte 0 picks the chunk size the stream is fed in (reads from a socket or tty split
// frames anywhere); the rest is the stream. Every decoded frame goes through the PoseTracker, so
// payload decoding, HOME/SYSTEM_TIME/TIMESYNC handling and ENU conversion see hostile values too.
// Invariants checked (abort = finding): byte accounting, frame counts within what the bytes allow.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "uavloc/mavlink/decoder.hpp"
#include "uavloc/mavlink/pose_tracker.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace uavloc;
  if (size == 0) return 0;
  const size_t chunk = 1 + data[0] % 64;
  data += 1;
  size -= 1;
  mav::FrameDecoder decoder;
  mav::PoseTracker::Params p;
  p.home_from_autopilot = (chunk & 1) != 0;
  mav::PoseTracker tracker(geo::EnuFrame(geo::Geodetic{43.1107, 12.3892, 300.0}), p);
  int64_t now_ns = 1'765'000'000'000'000'000;
  for (size_t off = 0; off < size; off += chunk) {
    const size_t n = off + chunk <= size ? chunk : size - off;
    decoder.feed(data + off, n, [&](const mavlink_message_t& m) {
      if (auto pose = tracker.on_message(m, now_ns)) {
        if (pose->usable && !pose->enu_m.allFinite()) std::abort();  // a usable pose must be a number
      }
    });
    now_ns += 10'000'000;
    tracker.update_link(now_ns);
  }
  const auto& s = decoder.stats();
  // The smallest frame is a v1 frame with an empty payload: 8 bytes.
  if (s.bytes != size || s.frames * 8 > size || s.frames != s.frames_v1 + s.frames_v2) std::abort();
  return 0;
}
