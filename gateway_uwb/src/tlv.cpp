#include "uavloc/uwb/tlv.hpp"

#include <algorithm>
#include <vector>

namespace uavloc::uwb::tlv {

namespace {

uint8_t u8(const std::string& b, size_t i) { return static_cast<uint8_t>(b[i]); }
uint32_t u32le(const std::string& b, size_t i) {
  return uint32_t{u8(b, i)} | uint32_t{u8(b, i + 1)} << 8 | uint32_t{u8(b, i + 2)} << 16 |
         uint32_t{u8(b, i + 3)} << 24;
}
uint16_t u16le(const std::string& b, size_t i) {
  return static_cast<uint16_t>(u8(b, i) | u8(b, i + 1) << 8);
}
int32_t i32le(const std::string& b, size_t i) { return static_cast<int32_t>(u32le(b, i)); }

void put32(std::string& out, uint32_t v) {
  for (int k = 0; k < 4; ++k) out.push_back(static_cast<char>((v >> (8 * k)) & 0xFF));
}

constexpr size_t kStatusBytes = 3;                    // 40 01 err
constexpr size_t kPositionEnd = kStatusBytes + 15;   // 41 0D + 13
constexpr size_t kRangesHeaderEnd = kPositionEnd + 3; // 49 len count

}  // namespace

std::string_view status_name(uint8_t code) {
  switch (code) {
    case 0: return "ok";
    case 1: return "unknown_cmd";
    case 2: return "internal";
    case 3: return "invalid_param";
    case 4: return "busy";
    case 5: return "not_permitted";
    default: return "other";
  }
}

void TlvDecoder::abandon(size_t fail_at, ParseError kind) {
  // A new response start inside the abandoned candidate: this one was cut short by it.
  bool cut = false;
  for (size_t k = 1; k + 1 < std::min(fail_at + 1, buf_.size()); ++k) {
    if (u8(buf_, k) == kTypeStatus && u8(buf_, k + 1) == 0x01) {
      cut = true;
      break;
    }
  }
  count(cut ? ParseError::kTruncated : kind);
  buf_.erase(0, 1);
  in_garbage_ = true;  // the bytes up to the next start belong to the abandoned candidate
}

long TlvDecoder::decode_one(const ResponseFn& on_response) {
  if (buf_.size() < 2) return 0;
  if (u8(buf_, 1) != 0x01) {  // 40 not followed by 01: not a start
    buf_.erase(0, 1);
    if (!in_garbage_) count(ParseError::kNotARecord);
    in_garbage_ = true;
    return -1;
  }
  if (buf_.size() < kStatusBytes) return 0;
  Response r;
  r.status = u8(buf_, 2);
  r.epoch.format = Format::kTlv;
  if (r.status != 0) {
    on_response(r);
    return static_cast<long>(kStatusBytes);
  }
  if (buf_.size() < kStatusBytes + 2) return 0;
  if (u8(buf_, 3) != kTypePosition || u8(buf_, 4) != 0x0D) {
    abandon(3, ParseError::kBadField);
    return -1;
  }
  if (buf_.size() < kRangesHeaderEnd) return 0;
  const uint8_t type = u8(buf_, kPositionEnd);
  if (type != kTypeRanges) {  // 48 (anchor mode) or anything else
    abandon(kPositionEnd, ParseError::kBadField);
    return -1;
  }
  const size_t len = u8(buf_, kPositionEnd + 1);
  const size_t n = u8(buf_, kPositionEnd + 2);
  if (n > kMaxAnchorsPerRecord || len != 1 + n * kBytesPerAnchor) {
    abandon(kPositionEnd + 2, ParseError::kBadCount);
    return -1;
  }
  const size_t total = kRangesHeaderEnd + n * kBytesPerAnchor;
  if (buf_.size() < total) return 0;
  // The start of a complete response (40 01 00 41 0D) inside this one: it was cut short and its
  // declared length swallowed the next response. Only the candidate's own bytes are looked at, so
  // the result does not depend on where reads cut the stream.
  static constexpr std::string_view kSignature{"\x40\x01\x00\x41\x0D", 5};
  if (const size_t k = buf_.find(kSignature, 1); k != std::string::npos && k + kSignature.size() <= total) {
    count(ParseError::kTruncated);
    buf_.erase(0, k);
    in_garbage_ = false;
    return -1;
  }

  const uint8_t qf = u8(buf_, 17);
  if (qf <= 100) {
    r.epoch.position = TagPosition{i32le(buf_, 5) / 1000.0, i32le(buf_, 9) / 1000.0,
                                   i32le(buf_, 13) / 1000.0, qf};
  }
  for (size_t a = 0; a < n; ++a) {
    const size_t o = kRangesHeaderEnd + a * kBytesPerAnchor;
    const uint16_t address = u16le(buf_, o);
    const auto mm = static_cast<int32_t>(u32le(buf_, o + 2));  // negative: a broken value
    const uint8_t q = u8(buf_, o + 6);
    const double d = mm / 1000.0;
    if (mm < 0 || q > 100 || !(d <= limits_.max_distance_m)) {
      ++r.rejected;
      continue;
    }
    r.epoch.ranges.push_back(Range{address, d, q});
  }
  r.raw_ranges = buf_.substr(kPositionEnd, total - kPositionEnd);
  on_response(r);
  return static_cast<long>(total);
}

void TlvDecoder::feed(std::string_view bytes, const ResponseFn& on_response) {
  for (size_t p = 0; p < bytes.size();) {
    // Bounded buffering: append what may complete the current candidate, then decode.
    const size_t take = std::min(bytes.size() - p, kMaxResponseBytes);
    buf_.append(bytes.substr(p, take));
    p += take;
    for (;;) {
      const size_t start = buf_.find(static_cast<char>(kTypeStatus));
      if (start == std::string::npos) {
        if (!buf_.empty() && !in_garbage_) count(ParseError::kNotARecord);
        if (!buf_.empty()) in_garbage_ = true;
        buf_.clear();
        break;
      }
      if (start > 0) {
        if (!in_garbage_) count(ParseError::kNotARecord);
        in_garbage_ = true;
        buf_.erase(0, start);
      }
      const long used = decode_one(on_response);
      if (used == 0) break;  // need more bytes
      if (used > 0) {
        buf_.erase(0, static_cast<size_t>(used));
        in_garbage_ = false;
      }
    }
  }
}

bool TlvDecoder::flush_partial() {
  if (buf_.empty()) return false;
  count(ParseError::kTruncated);
  buf_.clear();
  in_garbage_ = false;
  return true;
}

std::array<uint64_t, kParseErrorCount> TlvDecoder::take_errors() {
  auto out = new_errors_;
  new_errors_ = {};
  return out;
}

std::string encode_status(uint8_t err) {
  return std::string{static_cast<char>(kTypeStatus), 0x01, static_cast<char>(err)};
}

std::string encode_loc_get(const std::vector<AnchorEntry>& anchors, int32_t x_mm, int32_t y_mm,
                           int32_t z_mm, uint8_t qf) {
  const size_t n = std::min<size_t>(anchors.size(), kMaxAnchorsPerRecord);
  std::string out = encode_status(0);
  out.push_back(static_cast<char>(kTypePosition));
  out.push_back(0x0D);
  put32(out, static_cast<uint32_t>(x_mm));
  put32(out, static_cast<uint32_t>(y_mm));
  put32(out, static_cast<uint32_t>(z_mm));
  out.push_back(static_cast<char>(qf));
  out.push_back(static_cast<char>(kTypeRanges));
  out.push_back(static_cast<char>(1 + n * kBytesPerAnchor));
  out.push_back(static_cast<char>(n));
  for (size_t a = 0; a < n; ++a) {
    const auto& e = anchors[a];
    out.push_back(static_cast<char>(e.address & 0xFF));
    out.push_back(static_cast<char>(e.address >> 8));
    put32(out, e.distance_mm);
    out.push_back(static_cast<char>(e.quality));
    put32(out, static_cast<uint32_t>(e.x_mm));
    put32(out, static_cast<uint32_t>(e.y_mm));
    put32(out, static_cast<uint32_t>(e.z_mm));
    out.push_back(static_cast<char>(e.pos_quality));
  }
  return out;
}

}  // namespace uavloc::uwb::tlv
