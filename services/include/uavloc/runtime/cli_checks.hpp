#pragma once
// Number validators for CLI11 options that refuse NaN and infinities. CLI11's own
// (PositiveNumber, NonNegativeNumber, Range) compare, and every comparison with NaN is false, so
// `--altitude nan` passed them and was then ignored or used (issue 15). Validators run on the
// option's text before conversion, so a negative value for an unsigned option ("--seed -1") is
// refused here instead of wrapping.
#include <CLI/CLI.hpp>

#include <cmath>
#include <limits>
#include <sstream>
#include <string>

namespace uavloc::cli {

// A finite number in [lo, hi] (lo_open / hi_open: excluded).
inline CLI::Validator number(double lo, double hi, bool lo_open = false, bool hi_open = false) {
  std::ostringstream desc;
  desc << (lo_open ? "(" : "[") << lo << " - " << hi << (hi_open ? ")" : "]");
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(text, v)) return "'" + text + "' is not a number";
        if (!std::isfinite(v)) return "'" + text + "' is not a finite number";
        if (v < lo || v > hi || (lo_open && v == lo) || (hi_open && v == hi)) {
          std::ostringstream s;
          s << text << " is not in " << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
          return s.str();
        }
        return {};
      },
      desc.str());
}

// > 0, finite.
inline CLI::Validator positive() { return number(0, std::numeric_limits<double>::max(), true).description("POSITIVE"); }
// >= 0, finite.
inline CLI::Validator non_negative() {
  return number(0, std::numeric_limits<double>::max()).description("NONNEGATIVE");
}
// In [lo, hi], finite.
inline CLI::Validator range(double lo, double hi) { return number(lo, hi); }

}  // namespace uavloc::cli
