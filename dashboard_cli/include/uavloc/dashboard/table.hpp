#pragma once
// The plain-text table view: fixed-width columns, every line at most kTableWidth characters.
//
//   uavloc dashboard  2023-11-14T22:13:20.000Z  primary lsq
//   mission <id>  phase <phase>  h .. m  h0 .. m  .. m/s  <n> GDs
//   error model  eps_s .. m  gamma_d .. m  gamma_h .. m
//   GD        true x  true y   est x   est y   error   bound      n  status       reason
//   <one row per GD: truth, the primary algorithm's estimate; "no estimate" when only others have>
//   summary       localized     mean   median      p95      max
//   <one line per algorithm>
//   drone <id> x .. y .. z .. link .. fix .. age <seconds since its stamp>  (one line each)
//   service <id> ... (one line each)
// Unknown numbers print as "-"; a number too wide for its column switches to %g; text too long for
// its column is cut and ends in "~".
#include <string>
#include <string_view>

#include "uavloc/dashboard/snapshot.hpp"

namespace uavloc::dashboard {

inline constexpr size_t kTableWidth = 100;

// The table of a finalized snapshot, each line ending in '\n'.
std::string render_table(const Snapshot& s, const std::string& primary);

// "ignored: 3 unknown GDs, 1 unknown algorithm (812 samples; ...)" (Snapshot::ignored).
std::string ignored_line(const Ignored& i);

// s with control characters (which would break a terminal layout) replaced by '?'.
std::string printable(std::string_view s);

// "2023-11-14T22:13:20.123Z" (UTC, milliseconds); "-" for 0.
std::string format_utc(int64_t stamp_ns);

}  // namespace uavloc::dashboard
