#pragma once
// The DWM1001 binary TLV API as the host sees it on the UART (the DWM1001 Firmware API Guide and PANS shell output; docs/dwm1001.md):
// the gateway writes `dwm_loc_get` (0C 00) and the module answers
//
//   40 01 <err>                                   status; err != 0 ends the response
//   41 0D <x:i32> <y:i32> <z:i32> <qf:u8>         the tag's position, mm, little-endian
//   49 <len> <count> count x { <addr:u16> <dist_mm:u32> <qf:u8> <anchor pos: 3 x i32 + u8> }
//                                                 len = 1 + 20 * count, count <= 14
//
// TlvDecoder turns a byte stream cut at arbitrary points (one byte at a time included) into
// responses. Contracts:
// - A response starts at `40 01`. Bytes before it are garbage: each run of skipped bytes counts
//   one kNotARecord.
// - A candidate that turns out malformed (41 0D missing: kBadField; 49 missing or a 48 anchor-mode
//   block: kBadField; len != 1 + 20 * count or count > 14: kBadCount) is abandoned and decoding
//   resumes at its second byte, so a valid response glued after a broken one is still found.
//   When a new `40 01` start lies inside the abandoned candidate, the candidate was a response cut
//   short by the next one and is counted kTruncated instead.
// - A complete candidate with the signature of a response start (40 01 00 41 0D) wholly inside it
//   was cut short and its declared length swallowed the next response: it is dropped as kTruncated
//   and decoding resumes at that start. The decoded responses never depend on read boundaries.
//   Residual risk, inherent to length-prefixed framing: a response cut within its last 4 bytes
//   and followed at once by another decodes as a wrong response; the gateway avoids it by never having
//   two requests outstanding (a cut response is followed by silence and flushed at the timeout).
// - flush_partial() (the caller's response timeout) drops an incomplete candidate as kTruncated.
// - Memory is bounded: at most one maximal response (301 bytes) is buffered.
// - Value checks as for the line formats: distances above ParseLimits::max_distance_m (uint32 mm;
//   values >= 2^31 are negative int32s from a broken device and rejected too) and anchor
//   qualities above 100 are dropped and counted in `rejected`; a position with qf > 100 is dropped.
// Not thread-safe (one reader thread).
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "uavloc/uwb/parsers.hpp"

namespace uavloc::uwb::tlv {

inline constexpr std::string_view kLocGetRequest{"\x0C\x00", 2};
inline constexpr uint8_t kTypeStatus = 0x40;
inline constexpr uint8_t kTypePosition = 0x41;
inline constexpr uint8_t kTypeRangesAnchorMode = 0x48;
inline constexpr uint8_t kTypeRanges = 0x49;
inline constexpr size_t kBytesPerAnchor = 20;
inline constexpr size_t kMaxResponseBytes = 3 + 15 + 3 + kMaxAnchorsPerRecord * kBytesPerAnchor;

// The status codes of `40 01 <err>`.
enum class Status : uint8_t {
  kOk = 0,
  kUnknownCommand = 1,  // unknown command or broken TLV
  kInternal = 2,
  kInvalidParameter = 3,
  kBusy = 4,
  kNotPermitted = 5,
};
inline constexpr size_t kStatusCount = 6;
// "ok", "unknown_cmd", "internal", "invalid_param", "busy", "not_permitted"; other codes: "other".
std::string_view status_name(uint8_t code);

struct Response {
  uint8_t status = 0;
  Epoch epoch;             // format kTlv; empty when status != 0
  std::string raw_ranges;  // the 49 block as received (duplicate detection)
  uint32_t rejected = 0;   // ranges dropped by the value checks
};

class TlvDecoder {
 public:
  using ResponseFn = std::function<void(const Response&)>;
  explicit TlvDecoder(ParseLimits limits = {}) : limits_(limits) {}

  void feed(std::string_view bytes, const ResponseFn& on_response);
  // Drops an incomplete response (counted kTruncated). Returns whether something was dropped.
  bool flush_partial();
  size_t pending_bytes() const { return buf_.size(); }
  uint64_t errors(ParseError e) const { return errors_[static_cast<size_t>(e)]; }
  // Problems since the last call, by kind (for the caller's counters), then cleared.
  std::array<uint64_t, kParseErrorCount> take_errors();

 private:
  // Tries to decode a response at the start of buf_. Returns bytes consumed (> 0), 0 when more
  // bytes are needed, or a negative value after abandoning the candidate (one byte dropped).
  long decode_one(const ResponseFn& on_response);
  void abandon(size_t fail_at, ParseError kind);
  void count(ParseError e) {
    ++errors_[static_cast<size_t>(e)];
    ++new_errors_[static_cast<size_t>(e)];
  }

  ParseLimits limits_;
  std::string buf_;
  bool in_garbage_ = false;
  std::array<uint64_t, kParseErrorCount> errors_{};
  std::array<uint64_t, kParseErrorCount> new_errors_{};
};

// Encodes a dwm_loc_get response (the simulator and the tests speak the device side with it).
struct AnchorEntry {
  uint16_t address = 0;
  uint32_t distance_mm = 0;
  uint8_t quality = 100;
  int32_t x_mm = 0, y_mm = 0, z_mm = 0;
  uint8_t pos_quality = 100;
};
std::string encode_loc_get(const std::vector<AnchorEntry>& anchors, int32_t x_mm = 0, int32_t y_mm = 0,
                           int32_t z_mm = 0, uint8_t qf = 0);
std::string encode_status(uint8_t err);

}  // namespace uavloc::uwb::tlv
