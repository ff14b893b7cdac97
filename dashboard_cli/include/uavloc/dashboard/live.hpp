#pragma once
// The live full-screen view as a pure function: a Snapshot and the view's options in, the lines of
// one frame out (each at most `width` visible characters, at most `height` lines), so it is tested
// on fixed snapshots like the other views; the executable only puts frames on the terminal.
//
// Layout (80x24 holds 10 GDs, 8 algorithms and 5 services):
//   header     mission, phase, data time, the algorithm shown, the sort key, the keys
//   drones     position, altitude, link, GPS fix, progress bar along the planned path, time left
//   GD table   id, truth, the shown algorithm's estimate, error, bound, measurements, one status
//              letter per algorithm (in the summary's column order), seconds since the last range
//   summary    per algorithm (columns): localized, mean, median, p95, max error
//   services   alive or DEAD, state, counters, last error
//   map        right of the tables when the terminal is at least kMapMinWidth wide; full screen
//              with the 'm' key
// Lines that do not fit are dropped from the bottom, the last kept line saying how many.
// Colour (ANSI SGR) only when LiveOptions::colour; visible widths never count escape sequences.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "uavloc/dashboard/snapshot.hpp"

namespace uavloc::dashboard {

enum class SortKey { kId, kError, kAge };
std::string_view to_string(SortKey k);

inline constexpr size_t kLeftPaneWidth = 68;
inline constexpr size_t kMapMinWidth = kLeftPaneWidth + 1 + 24;

struct LiveOptions {
  size_t width = 80;
  size_t height = 24;
  bool colour = false;
  std::string primary = "lsq";
  std::string map_algorithm;  // the algorithm shown in the table and on the map; empty: primary
  SortKey sort = SortKey::kId;
  bool full_map = false;
};

// The algorithms the view offers: every algorithm of the snapshot plus the primary, by name.
std::vector<std::string> live_algorithms(const Snapshot& s, const std::string& primary);

// One frame of a finalized snapshot.
std::vector<std::string> render_live(const Snapshot& s, const LiveOptions& opt);

// The map alone: a caption line, then a framed grid of width x (height - 1) characters. o truth,
// + estimate of `algorithm` (* when in the same cell as its truth), @ drone, . its track.
std::vector<std::string> render_map(const Snapshot& s, const std::string& algorithm, size_t width,
                                    size_t height, bool colour);

// "[#####-----]" of exactly `width` characters (at least 3) for a fraction in [0, 1] (clamped;
// NaN gives "[?---]"-style unknown: all '-').
std::string progress_bar(double fraction, size_t width);

// Characters on screen: ANSI CSI sequences do not count, a UTF-8 sequence counts once.
size_t visible_width(std::string_view s);

enum class KeyAction { kNone, kQuit, kChanged };
// q/Q quits; a/A next/previous algorithm; s cycles the sort key (id, error, age); m toggles the
// full-screen map. Other keys do nothing.
KeyAction apply_key(char key, const Snapshot& s, LiveOptions& opt);

}  // namespace uavloc::dashboard
