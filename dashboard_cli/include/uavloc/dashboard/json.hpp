#pragma once
// The JSON report (a PUBLIC INTERFACE: consumers parse it; fields may be added, never renamed or
// removed) and the small JSON emitter it is written with.
//
// Report schema (pretty-printed, 2-space indent, keys in this order, additions after):
//   {"mission": {"mission_id", "phase", "altitude_m", "gd_height_m", "speed_mps", "gd_count",
//                "eps_s_m", "gamma_d_m", "gamma_h_m", "stamp_ns", +"known",
//                +"scan_spacing_m", +"area_x_min_m", +"area_x_max_m", +"area_y_min_m",
//                +"area_y_max_m"},
//    "gds": [{"gd_id", "truth": {"x_m", "y_m", +"z_m"},
//             "estimates": {"<algorithm>": {"x_m", "y_m", "error_m", "bound_m", "n", "status",
//                                            +"reason", +"stamp_ns", +"cov_xx_m2", +"cov_xy_m2",
//                                            +"cov_yy_m2", +"crb_m" (when known)}}, +"last_range_ns"}],
//    "summary": {"<algorithm>": {"localized", "mean_error_m", "median_error_m", "p95_error_m",
//                                "max_error_m", +"gds", +"final", +"failed", +"evaluated"}},
//    "drones": [{"drone_id", "x_m", "y_m", "z_m", "link", "stamp_ns", +"fix_type", +"progress_m",
//                +"path_length_m", +"remaining_s"}],
//    "services": [{"service", "alive", "counters": {"<name>": <count>}, +"kind", +"state",
//                  +"last_error", +"stamp_ns", +"pid"}],
//    +"complete", +"all_localized", +"primary", +"generated_ns"}
// Numbers that are not finite (unknown values) are null; stamps and counts are JSON integers.
// A GD without truth has null truth coordinates; phase is "unknown" before any MissionState.
#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "uavloc/dashboard/snapshot.hpp"

namespace uavloc::dashboard {

// The string as a JSON string literal, quotes included: '"' and '\\' escaped, control characters as
// \b \f \n \r \t or \u00XX; valid UTF-8 passes through, every byte of an invalid UTF-8 sequence
// becomes \ufffd (so the output is always valid JSON text).
std::string json_quote(std::string_view s);
// Shortest text that reads back to the same double; "null" for NaN and infinities.
std::string json_number(double v);

// Streaming pretty-printer. Usage errors (a value where a key is due, unbalanced ends) throw
// std::logic_error. Empty containers print as {} and [].
class JsonWriter {
 public:
  JsonWriter& begin_object();
  JsonWriter& end_object();
  JsonWriter& begin_array();
  JsonWriter& end_array();
  JsonWriter& key(std::string_view k);
  JsonWriter& value(std::string_view s);
  JsonWriter& value(const char* s) { return value(std::string_view(s)); }
  JsonWriter& value(const std::string& s) { return value(std::string_view(s)); }
  JsonWriter& value(double v);
  JsonWriter& value(bool b);
  template <class I>
    requires(std::is_integral_v<I> && !std::is_same_v<I, bool>)
  JsonWriter& value(I i) {
    if constexpr (std::is_signed_v<I>) {
      return raw(std::to_string(static_cast<long long>(i)));
    } else {
      return raw(std::to_string(static_cast<unsigned long long>(i)));
    }
  }
  JsonWriter& null() { return raw("null"); }

  // The document followed by a newline; throws std::logic_error if it is not complete.
  std::string str() const;

 private:
  JsonWriter& raw(std::string_view text);  // a scalar value, already JSON
  void before_value();
  void newline_indent(size_t level);

  struct Level {
    bool object;
    size_t count = 0;
    bool key_pending = false;
  };
  std::string out_;
  std::vector<Level> stack_;
  bool done_ = false;
};

struct ReportInfo {
  std::string primary = "lsq";  // the algorithm that decides "complete" and "all_localized"
};

// The report of a finalized snapshot. "complete" is is_complete() and "all_localized" is
// all_localized() of the snapshot for info.primary (model.hpp), so a report written on timeout
// says "complete": false.
std::string report_json(const Snapshot& s, const ReportInfo& info);

// Writes content to path.tmp, then renames it onto path, so readers see the old file or the whole
// new one, never a partial one. Throws std::runtime_error naming the file and the OS error.
void write_file_atomic(const std::string& path, std::string_view content);

}  // namespace uavloc::dashboard
