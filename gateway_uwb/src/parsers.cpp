#include "uavloc/uwb/parsers.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>

namespace uavloc::uwb {

namespace {

using sv = std::string_view;

constexpr sv kLecStart = "DIST,";
constexpr sv kLepStart = "POS,";

sv trim(sv s) {
  const auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

std::vector<sv> split(sv s, char sep) {
  std::vector<sv> out;
  size_t pos = 0;
  for (;;) {
    const size_t next = s.find(sep, pos);
    if (next == sv::npos) {
      out.push_back(s.substr(pos));
      return out;
    }
    out.push_back(s.substr(pos, next - pos));
    pos = next + 1;
  }
}

size_t count_occurrences(sv s, sv what) {
  size_t n = 0;
  for (size_t p = s.find(what); p != sv::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

// The whole token as a double (any value from_chars accepts, NaN and infinities included).
std::optional<double> to_double(sv t) {
  if (t.empty()) return std::nullopt;
  double v = 0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || end != t.data() + t.size()) return std::nullopt;
  return v;
}

std::optional<double> to_finite(sv t) {
  auto v = to_double(t);
  if (!v || !std::isfinite(*v)) return std::nullopt;
  return v;
}

std::optional<unsigned> to_uint(sv t, unsigned max) {
  if (t.empty()) return std::nullopt;
  unsigned v = 0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || end != t.data() + t.size() || v > max) return std::nullopt;
  return v;
}

bool is_hex(char c) {
  return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
}

// 1..4 hex digits (exactly `exact` when non-zero).
std::optional<uint16_t> to_hex16(sv t, size_t exact = 0) {
  if (t.empty() || t.size() > 4 || (exact != 0 && t.size() != exact)) return std::nullopt;
  for (char c : t) {
    if (!is_hex(c)) return std::nullopt;
  }
  unsigned v = 0;
  std::from_chars(t.data(), t.data() + t.size(), v, 16);
  return static_cast<uint16_t>(v);
}

// Applies the value checks; adds the range or counts it rejected.
void accept_range(LineResult& r, uint16_t address, double d, const ParseLimits& limits,
                  std::optional<uint8_t> quality = std::nullopt) {
  if (!(d >= 0.0 && d <= limits.max_distance_m)) {  // also false for NaN
    ++r.rejected;
    return;
  }
  r.epoch.ranges.push_back(Range{address, d, quality});
}

// Parses x,y,z,qf from four tokens into a position.
std::optional<TagPosition> to_position(sv x, sv y, sv z, sv qf, LineResult& r) {
  const auto px = to_finite(x), py = to_finite(y), pz = to_finite(z);
  const auto q = to_uint(qf, 100);
  if (!px || !py || !pz || !q) {
    r.add(ParseError::kBadNumber);
    return std::nullopt;
  }
  return TagPosition{*px, *py, *pz, static_cast<uint8_t>(*q)};
}

// lec: "POS,x,y,z,qf" at tokens[i]; must end the line.
void lec_position(const std::vector<sv>& t, size_t i, LineResult& r) {
  if (i + 4 >= t.size()) {
    r.add(ParseError::kTruncated);
    return;
  }
  if (i + 5 != t.size()) {
    r.add(ParseError::kBadField);
    return;
  }
  r.epoch.position = to_position(t[i + 1], t[i + 2], t[i + 3], t[i + 4], r);
}

bool looks_like_anchor_label(sv t) {
  if (t.size() < 3 || t.substr(0, 2) != "AN") return false;
  for (char c : t.substr(2)) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

// --- les helpers ---

struct LesAnchor {
  uint16_t address;
  double distance_m;
};

enum class TokenResult { kOk, kBadAddress, kBadNumber, kMalformed };

// "HHHH[x,y,z]=d"
TokenResult les_anchor(sv t, LesAnchor& out) {
  const size_t open = t.find('[');
  const size_t close = t.find(']');
  if (open == sv::npos || close == sv::npos || close < open || close + 1 >= t.size() ||
      t[close + 1] != '=') {
    return TokenResult::kMalformed;
  }
  const auto addr = to_hex16(t.substr(0, open), 4);
  if (!addr) return TokenResult::kBadAddress;
  const auto xyz = split(t.substr(open + 1, close - open - 1), ',');
  if (xyz.size() != 3) return TokenResult::kMalformed;
  for (sv c : xyz) {
    if (!to_finite(c)) return TokenResult::kBadNumber;
  }
  const auto d = to_double(t.substr(close + 2));
  if (!d) return TokenResult::kBadNumber;
  out = {*addr, *d};
  return TokenResult::kOk;
}

// An anchor token starts at p: four hex digits then '['.
bool les_anchor_start_at(sv line, size_t p) {
  if (p + 5 > line.size() || line[p + 4] != '[') return false;
  for (size_t k = 0; k < 4; ++k) {
    if (!is_hex(line[p + k])) return false;
  }
  return true;
}

bool is_les_terminator(sv token) {
  return token.substr(0, 6) == "le_us=" || token.substr(0, 4) == "est[";
}

// Start of the last les record in the line: position 0, an anchor start glued to a non-space,
// or an anchor token that follows a record terminator (le_us / est).
size_t les_last_record_start(sv line) {
  size_t start = 0;
  bool after_terminator = false;
  for (size_t p = 0; p < line.size(); ++p) {
    const bool token_start = p == 0 || line[p - 1] == ' ';
    if (token_start && is_les_terminator(line.substr(p))) after_terminator = true;
    if (p > 0 && les_anchor_start_at(line, p) && (!token_start || after_terminator)) {
      start = p;
      after_terminator = false;
    }
  }
  return start;
}

}  // namespace

std::string_view to_string(Format f) {
  switch (f) {
    case Format::kLec: return "lec";
    case Format::kLes: return "les";
    case Format::kLep: return "lep";
    case Format::kLines: return "lines";
    case Format::kTlv: return "tlv";
  }
  return "?";
}

std::optional<Format> parse_format(std::string_view name) {
  for (Format f : {Format::kLec, Format::kLes, Format::kLep, Format::kLines, Format::kTlv}) {
    if (to_string(f) == name) return f;
  }
  return std::nullopt;
}

std::string_view to_string(ParseError e) {
  switch (e) {
    case ParseError::kNotARecord: return "not_a_record";
    case ParseError::kTruncated: return "truncated";
    case ParseError::kGlued: return "glued";
    case ParseError::kBadCount: return "bad_count";
    case ParseError::kBadNumber: return "bad_number";
    case ParseError::kBadAddress: return "bad_address";
    case ParseError::kBadField: return "bad_field";
  }
  return "?";
}

bool LineResult::ok() const {
  for (auto n : errors) {
    if (n != 0) return false;
  }
  return true;
}

LineResult parse_lec(std::string_view line, const ParseLimits& limits) {
  LineResult r;
  r.epoch.format = Format::kLec;
  line = trim(line);
  const size_t start = line.rfind(kLecStart);
  if (start == sv::npos) {
    r.add(ParseError::kNotARecord);
    return r;
  }
  if (start > 0) {
    const size_t fragments = std::max<size_t>(1, count_occurrences(line.substr(0, start), kLecStart));
    r.add(ParseError::kGlued, static_cast<uint16_t>(std::min<size_t>(fragments, 0xFFFF)));
  }
  const std::vector<sv> t = split(line.substr(start), ',');  // t[0] == "DIST"
  if (t.size() < 2 || t[1].empty()) {
    r.add(ParseError::kTruncated);
    return r;
  }
  const auto count = to_uint(t[1], kMaxAnchorsPerRecord);
  if (!count) {
    r.add(ParseError::kBadCount);
    return r;
  }
  r.record = true;

  size_t i = 2;
  for (unsigned n = 0; n < *count; ++n, i += 6) {
    if (i >= t.size()) {
      r.add(ParseError::kTruncated);
      return r;
    }
    if (t[i] == "POS") {  // fewer anchors than announced
      r.add(ParseError::kBadCount);
      lec_position(t, i, r);
      return r;
    }
    const std::string label = "AN" + std::to_string(n);
    if (t[i] != label) {
      const bool cut_label = i + 1 == t.size() && sv(label).substr(0, t[i].size()) == t[i];
      r.add(cut_label ? ParseError::kTruncated : ParseError::kBadField);
      return r;
    }
    // All six fields present, and the distance provably complete: followed by a separator, or the
    // last field of a record that announced exactly this many anchors.
    const bool last_anchor = n + 1 == *count;
    if (i + 5 + (last_anchor ? 0 : 1) >= t.size()) {
      r.add(ParseError::kTruncated);
      return r;
    }
    const auto address = to_hex16(t[i + 1]);
    if (!address) {
      r.add(ParseError::kBadAddress);
      return r;
    }
    if (!to_finite(t[i + 2]) || !to_finite(t[i + 3]) || !to_finite(t[i + 4])) {
      r.add(ParseError::kBadNumber);
      return r;
    }
    const auto d = to_double(t[i + 5]);
    if (!d) {
      r.add(ParseError::kBadNumber);
      return r;
    }
    accept_range(r, *address, *d, limits);
  }
  if (i == t.size()) return r;  // no POS: the tag has no estimate
  if (t[i] == "POS") {
    lec_position(t, i, r);
  } else {
    r.add(looks_like_anchor_label(t[i]) ? ParseError::kBadCount : ParseError::kBadField);
  }
  return r;
}

LineResult parse_les(std::string_view line, const ParseLimits& limits) {
  LineResult r;
  r.epoch.format = Format::kLes;
  line = trim(line);
  const size_t start = line.empty() ? 0 : les_last_record_start(line);
  std::vector<sv> tokens;
  for (sv tok : split(line.substr(start), ' ')) {
    if (!tok.empty()) tokens.push_back(tok);
  }
  if (tokens.empty() || (!les_anchor_start_at(tokens[0], 0) && !is_les_terminator(tokens[0]))) {
    r.add(ParseError::kNotARecord);
    return r;
  }
  if (start > 0) r.add(ParseError::kGlued);
  r.record = true;

  // A les record is anchor tokens, then le_us=<n>, then est[...] (absent without an estimate).
  // Anchors are complete when a space follows them; a record that ends on an anchor token, with
  // no location-engine output after it, was cut, and its last anchor is not trusted.
  std::vector<LesAnchor> anchors;
  bool terminated = false;  // le_us or est seen
  bool stopped = false;     // an error ended the parse
  for (size_t k = 0; k < tokens.size() && !stopped; ++k) {
    const sv tok = tokens[k];
    const bool last = k + 1 == tokens.size();
    stopped = true;
    if (tok.substr(0, 6) == "le_us=") {
      if (terminated) {
        r.add(ParseError::kBadField);
      } else if (!to_uint(tok.substr(6), 0xFFFFFFFFu)) {
        r.add(last ? ParseError::kTruncated : ParseError::kBadNumber);
      } else {
        stopped = false;
      }
      terminated = true;
    } else if (tok.substr(0, 4) == "est[") {
      terminated = true;
      const bool closed = tok.back() == ']';
      const auto f = closed ? split(tok.substr(4, tok.size() - 5), ',') : std::vector<sv>{};
      if (!closed || f.size() != 4) {
        r.add(last ? ParseError::kTruncated : ParseError::kBadField);
      } else {
        r.epoch.position = to_position(f[0], f[1], f[2], f[3], r);
        if (!last) r.add(ParseError::kBadField);
      }
    } else if (terminated) {
      r.add(ParseError::kBadField);
    } else {
      LesAnchor a{};
      const TokenResult tr = les_anchor(tok, a);
      if (tr == TokenResult::kOk) {
        anchors.push_back(a);
        stopped = false;
      } else if (last) {
        r.add(ParseError::kTruncated);
      } else {
        r.add(tr == TokenResult::kBadAddress  ? ParseError::kBadAddress
              : tr == TokenResult::kBadNumber ? ParseError::kBadNumber
                                              : ParseError::kBadField);
      }
    }
  }
  if (!stopped && !terminated) {
    r.add(ParseError::kTruncated);
    anchors.pop_back();  // not empty: the loop ended on an accepted anchor
  }
  for (const auto& a : anchors) accept_range(r, a.address, a.distance_m, limits);
  return r;
}

LineResult parse_lep(std::string_view line, const ParseLimits&) {
  LineResult r;
  r.epoch.format = Format::kLep;
  line = trim(line);
  const size_t start = line.rfind(kLepStart);
  if (start == sv::npos) {
    r.add(ParseError::kNotARecord);
    return r;
  }
  if (start > 0) {
    const size_t fragments = std::max<size_t>(1, count_occurrences(line.substr(0, start), kLepStart));
    r.add(ParseError::kGlued, static_cast<uint16_t>(std::min<size_t>(fragments, 0xFFFF)));
  }
  const auto t = split(line.substr(start), ',');
  r.record = true;
  if (t.size() < 5) {
    r.add(ParseError::kTruncated);
    return r;
  }
  if (t.size() > 5) {
    r.add(ParseError::kBadField);
    return r;
  }
  r.epoch.position = to_position(t[1], t[2], t[3], t[4], r);
  return r;
}

LineResult parse_lines(std::string_view line, const ParseLimits& limits) {
  LineResult r;
  r.epoch.format = Format::kLines;
  line = trim(line);
  auto f = split(line, ',');
  if (f.size() < 2) {
    r.add(ParseError::kNotARecord);
    return r;
  }
  if (f.size() > 3) {
    r.add(ParseError::kBadField);
    return r;
  }
  for (auto& x : f) x = trim(x);
  sv addr = f[0];
  if (addr.substr(0, 2) == "0x" || addr.substr(0, 2) == "0X") addr.remove_prefix(2);
  const auto address = to_hex16(addr);
  if (!address) {
    r.add(ParseError::kBadAddress);
    return r;
  }
  const auto d = to_double(f[1]);
  if (!d) {
    r.add(ParseError::kBadNumber);
    return r;
  }
  std::optional<uint8_t> quality;
  if (f.size() == 3) {
    const auto q = to_uint(f[2], 100);
    if (!q) {
      r.add(ParseError::kBadNumber);
      return r;
    }
    quality = static_cast<uint8_t>(*q);
  }
  r.record = true;
  accept_range(r, *address, *d, limits, quality);
  return r;
}

LineResult parse_line(Format f, std::string_view line, const ParseLimits& limits) {
  switch (f) {
    case Format::kLec: return parse_lec(line, limits);
    case Format::kLes: return parse_les(line, limits);
    case Format::kLep: return parse_lep(line, limits);
    case Format::kLines: return parse_lines(line, limits);
    case Format::kTlv: break;  // binary: TlvDecoder
  }
  LineResult r;
  r.add(ParseError::kNotARecord);
  return r;
}

}  // namespace uavloc::uwb
