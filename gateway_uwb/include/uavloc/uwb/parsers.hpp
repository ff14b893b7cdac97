#pragma once
// Parsers for the line formats a UWB tag streams (the DWM1001 Firmware API Guide and PANS shell output; docs/dwm1001.md):
//
//   lec    DIST,<count>,AN0,<addr>,x,y,z,dist,...,AN<count-1>,...[,POS,x,y,z,qf]
//   les    <addr>[x,y,z]=dist ... le_us=<n> est[x,y,z,qf]
//   lep    POS,x,y,z,qf
//   lines  <address>,<distance_m>[,<quality>]   (other UWB boards; address in hex, "0x" optional)
//
// Every parser takes one complete line (no line terminator, see LineAssembler) and never throws.
// It returns what it could use and counts every problem by kind. Contracts:
// - Glued lines (a line cut short, the next starting in the middle of it) resynchronise on the
//   LAST record start in the line ("DIST," for lec, "POS," for lep, an anchor token glued to a
//   non-space for les); the dropped fragment(s) before it are counted as kGlued (one per fragment).
// - Partial records keep only anchors that are provably complete: an anchor whose distance is
//   followed by a separator. The last anchor of a record that ends early is rejected, because its
//   distance may itself have been cut ("3.4" from "3.44"). A record that ends before <count>
//   anchors is kTruncated; one whose anchors stop early at "POS" or continue past <count> is
//   kBadCount; in both cases the complete anchors are kept. Residual risk, inherent to the format:
//   a cut exactly inside the last distance of a lec record that carries no POS is undetectable.
// - A bad field (number, address, label) ends the parse of the record; anchors completed before it
//   are kept.
// - Distances that parse but are negative, NaN, infinite or above ParseLimits::max_distance_m are
//   dropped and counted in `rejected` (a value check, not a parse error).
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

namespace uavloc::uwb {

// kTlv: the binary API's dwm_loc_get response (tlv.hpp), not a line format.
enum class Format : uint8_t { kLec, kLes, kLep, kLines, kTlv };

// "lec", "les", "lep", "lines", "tlv" (also the RangeSample `source`).
std::string_view to_string(Format f);
std::optional<Format> parse_format(std::string_view name);

// One distance between the tag and an anchor (a GD).
struct Range {
  uint16_t address = 0;
  double distance_m = 0;
  std::optional<uint8_t> quality;  // 0..100 when the format carries one ("lines"); PANS: none
  bool operator==(const Range&) const = default;
};

// The tag's own position estimate (lec POS, les est, lep), in the anchors' frame.
struct TagPosition {
  double x_m = 0;
  double y_m = 0;
  double z_m = 0;
  uint8_t quality = 0;  // 0..100
  bool operator==(const TagPosition&) const = default;
};

// What one line yielded.
struct Epoch {
  Format format = Format::kLec;
  std::vector<Range> ranges;
  std::optional<TagPosition> position;
};

enum class ParseError : uint8_t {
  kNotARecord,  // no record start in the line (banner text, command echo, garbage)
  kTruncated,   // the record ends before all its fields
  kGlued,       // a fragment before the last record start was dropped
  kBadCount,    // lec <count> not a number in [0, kMaxAnchorsPerRecord], or anchors != count
  kBadNumber,   // a numeric field does not parse (or a coordinate is not finite, qf > 100)
  kBadAddress,  // an anchor address is not 1-4 hex digits (les: exactly 4)
  kBadField,    // an unexpected token where a label (ANi, POS, le_us, est) or the end was due
};
inline constexpr size_t kParseErrorCount = 7;

// "not_a_record", "truncated", "glued", "bad_count", "bad_number", "bad_address", "bad_field".
std::string_view to_string(ParseError e);

// The most anchors a record may list (the TLV API's limit; PANS tags range with at most 4).
inline constexpr unsigned kMaxAnchorsPerRecord = 14;

struct ParseLimits {
  double max_distance_m = 100.0;
};

struct LineResult {
  bool record = false;  // a record of the format was recognised; `epoch` holds its usable part
  Epoch epoch;
  std::array<uint16_t, kParseErrorCount> errors{};  // count per ParseError
  uint32_t rejected = 0;                            // distances dropped by the value checks

  uint32_t error_count(ParseError e) const { return errors[static_cast<size_t>(e)]; }
  bool ok() const;  // no parse error (rejected values are not parse errors)
  void add(ParseError e, uint16_t n = 1) { errors[static_cast<size_t>(e)] += n; }
};

LineResult parse_lec(std::string_view line, const ParseLimits& limits = {});
LineResult parse_les(std::string_view line, const ParseLimits& limits = {});
LineResult parse_lep(std::string_view line, const ParseLimits& limits = {});
LineResult parse_lines(std::string_view line, const ParseLimits& limits = {});

// Dispatches on the format.
LineResult parse_line(Format f, std::string_view line, const ParseLimits& limits = {});

}  // namespace uavloc::uwb
