#include "uavloc/dashboard/table.hpp"

#include <cmath>
#include <cstdio>
#include <ctime>

#include "uavloc/dashboard/model.hpp"
#include "uavloc/dashboard/summary.hpp"

namespace uavloc::dashboard {

namespace {

// At most `width` bytes; a cut string ends in '~' and never splits a UTF-8 sequence.
std::string cut(std::string_view s, size_t width) {
  std::string c = printable(s);
  if (c.size() <= width) return c;
  if (width == 0) return {};
  size_t n = width - 1;
  while (n > 0 && (static_cast<unsigned char>(c[n]) & 0xC0) == 0x80) --n;  // continuation byte
  return c.substr(0, n) + "~";
}

std::string rtrim(std::string s) {
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

// Fixed-point with `prec` decimals, or %g when that is wider than `width`; "-" when not finite.
std::string num(double v, int prec, size_t width) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v);
  if (std::string_view(buf).size() <= width) return buf;
  for (int p = static_cast<int>(width); p >= 1; --p) {
    std::snprintf(buf, sizeof buf, "%.*g", p, v);
    if (std::string_view(buf).size() <= width) return buf;
  }
  return std::string(width, '#');
}

std::string pad_left(std::string_view s, size_t width) {
  std::string c = cut(s, width);
  return std::string(width - c.size(), ' ') + c;
}

std::string pad_right(std::string_view s, size_t width) {
  std::string c = cut(s, width);
  return c + std::string(width - c.size(), ' ');
}

void line(std::string& out, const std::string& text) {
  out += rtrim(cut(text, kTableWidth));
  out += '\n';
}

double ns_to_s(int64_t ns) { return static_cast<double>(ns) * 1e-9; }

// GD table columns.
constexpr size_t kIdW = 8, kNumW = 7, kNW = 6, kStatusW = 12;
constexpr size_t kReasonW = kTableWidth - (kIdW + 6 * (1 + kNumW) + 1 + kNW + 2 + kStatusW + 1);

std::string gd_row(const std::string& id, const std::string cols[6], const std::string& n,
                   const std::string& status, const std::string& reason) {
  std::string r = pad_right(id, kIdW);
  for (int i = 0; i < 6; ++i) r += " " + pad_left(cols[i], kNumW);
  r += " " + pad_left(n, kNW);
  r += "  " + pad_right(status, kStatusW);
  r += " " + cut(reason, kReasonW);
  return r;
}

}  // namespace

std::string printable(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) c = '?';
  }
  return out;
}

std::string format_utc(int64_t stamp_ns) {
  if (stamp_ns == 0) return "-";
  int64_t secs = stamp_ns / 1'000'000'000;
  int64_t rem = stamp_ns % 1'000'000'000;
  if (rem < 0) {
    rem += 1'000'000'000;
    --secs;
  }
  const auto t = static_cast<std::time_t>(secs);
  std::tm tm{};
  if (gmtime_r(&t, &tm) == nullptr) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec,
                static_cast<int>(rem / 1'000'000));
  return buf;
}

std::string ignored_line(const Ignored& i) {
  auto many = [](size_t n, const char* what) {
    return std::to_string(n) + (n >= Model::kMaxIgnoredIds ? "+" : "") + " unknown " + what + (n == 1 ? "" : "s");
  };
  return "ignored: " + many(i.unknown_gds, "GD") + ", " + many(i.unknown_algorithms, "algorithm") + " (" +
         std::to_string(i.samples) + " samples; only the config's are shown)";
}

std::string render_table(const Snapshot& s, const std::string& primary) {
  std::string out;
  line(out, "uavloc dashboard  " + format_utc(s.taken_ns) + "  primary " + primary);

  const MissionView& m = s.mission;
  if (m.known) {
    line(out, "mission " + m.mission_id + "  phase " + std::string(to_string(m.phase)) + "  h " +
                  num(m.altitude_m, 1, 8) + " m  h0 " + num(m.gd_height_m, 1, 8) + " m  " +
                  num(m.speed_mps, 1, 8) + " m/s  " + std::to_string(m.gd_count) + " GDs");
    line(out, "error model  eps_s " + num(m.eps_s_m, 2, 8) + " m  gamma_d " +
                  num(m.gamma_d_m, 2, 8) + " m  gamma_h " + num(m.gamma_h_m, 2, 8) + " m");
  } else {
    line(out, "mission -  (no MissionState received)");
  }
  out += '\n';

  {
    const std::string head[6] = {"true x", "true y", "est x", "est y", "error", "bound"};
    line(out, gd_row("GD", head, "n", "status", "reason"));
  }
  if (s.gds.empty()) line(out, "(no GroundTruth or PositionEstimate received)");
  for (const GdView& gd : s.gds) {
    std::string cols[6] = {gd.truth_known ? num(gd.truth_x_m, 2, kNumW) : "-",
                           gd.truth_known ? num(gd.truth_y_m, 2, kNumW) : "-",
                           "-", "-", "-", "-"};
    std::string n = "-", status = "-", reason;
    const auto it = gd.estimates.find(primary);
    if (it != gd.estimates.end()) {
      const EstimateView& e = it->second;
      cols[2] = num(e.x_m, 2, kNumW);
      cols[3] = num(e.y_m, 2, kNumW);
      cols[4] = num(e.error_m, 2, kNumW);
      cols[5] = num(e.bound_m, 2, kNumW);
      n = std::to_string(e.n);
      status = to_string(e.status);
      reason = e.reason;
    } else if (!gd.estimates.empty()) {
      reason = "no estimate";
    }
    line(out, gd_row(gd.gd_id, cols, n, status, reason));
  }
  out += '\n';

  const auto summaries = summarize_all(s);
  char buf[256];
  std::snprintf(buf, sizeof buf, "%-14s %11s %8s %8s %8s %8s %6s %6s", "summary", "localized",
                "mean", "median", "p95", "max", "final", "failed");
  line(out, buf);
  if (summaries.empty()) line(out, "(no estimates)");
  for (const auto& [alg, sum] : summaries) {
    const std::string localized =
        std::to_string(sum.localized) + "/" + std::to_string(sum.gd_count);
    std::snprintf(buf, sizeof buf, "%-14s %11s %8s %8s %8s %8s %6zu %6zu",
                  pad_right(alg, 14).c_str(), cut(localized, 11).c_str(),
                  num(sum.mean_error_m, 2, 8).c_str(), num(sum.median_error_m, 2, 8).c_str(),
                  num(sum.p95_error_m, 2, 8).c_str(), num(sum.max_error_m, 2, 8).c_str(),
                  sum.final_count, sum.failed_count);
    line(out, buf);
  }
  out += '\n';

  if (s.drones.empty()) line(out, "drone -  (no DronePose received)");
  for (const DroneView& d : s.drones) {
    const bool dated = s.taken_ns != 0 && d.stamp_ns != 0;
    const std::string age = dated ? num(ns_to_s(s.taken_ns - d.stamp_ns), 1, 9) + " s" : "-";
    line(out, "drone " + pad_right(d.drone_id, 12) + " x " + pad_left(num(d.x_m, 2, 9), 9) +
                  "  y " + pad_left(num(d.y_m, 2, 9), 9) + "  z " + pad_left(num(d.z_m, 2, 9), 9) +
                  "  link " + pad_right(to_string(d.link), 7) + " fix " +
                  std::to_string(d.fix_type) + "  age " + age);
  }
  if (s.services.empty()) line(out, "service -  (no ServiceHealth received)");
  for (const ServiceView& sv : s.services) {
    std::string text = "service " + pad_right(sv.service, 26) + " " + pad_right(sv.kind, 15) + " " +
                       pad_right(sv.alive ? "alive" : "gone", 5) + " " +
                       pad_right(to_string(sv.state), 8);
    for (const auto& [name, count] : sv.counters) text += " " + name + "=" + std::to_string(count);
    if (!sv.last_error.empty()) text += "  error: " + sv.last_error;
    line(out, text);
  }
  if (s.ignored.any()) line(out, ignored_line(s.ignored));
  return out;
}

}  // namespace uavloc::dashboard
