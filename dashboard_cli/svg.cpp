#include "uavloc/dashboard/svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "uavloc/dashboard/summary.hpp"
#include "uavloc/dashboard/table.hpp"

namespace uavloc::dashboard {

namespace {

constexpr double kPlotPx = 640;   // the larger side of the map
constexpr double kMarginPx = 40;
constexpr double kLegendPx = 300;  // legend column right of the map

std::string xml_text(std::string_view s) {
  std::string out;
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u >= 0x7f) out += '?';
    else if (c == '&') out += "&amp;";
    else if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

std::string f1(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

std::string f2(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

// Colours of the known algorithms (paper's and ours), the rest from a palette by position.
std::string colour_of(const std::string& alg, size_t index) {
  static const std::pair<const char*, const char*> known[] = {
      {"lsq", "#1f77b4"},  {"scan", "#ff7f0e"}, {"omni", "#2ca02c"}, {"drbc", "#d62728"},
      {"drf", "#9467bd"},  {"ioc", "#8c564b"},  {"ioa", "#e377c2"},  {"robust", "#17becf"}};
  for (const auto& [name, c] : known) {
    if (alg == name) return c;
  }
  static const char* palette[] = {"#bcbd22", "#7f7f7f", "#aec7e8", "#ffbb78", "#98df8a", "#ff9896"};
  return palette[index % std::size(palette)];
}

struct Box {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  void add(double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  }
  bool empty() const { return !(x1 >= x0 && y1 >= y0); }
};

// 1, 2 or 5 times a power of ten, the largest not above v.
double nice_floor(double v) {
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {5.0, 2.0, 1.0}) {
    if (m * p <= v) return m * p;
  }
  return p;
}

}  // namespace

bool ellipse_95(double a, double b, double c, Ellipse& out) {
  if (!std::isfinite(a) || !std::isfinite(b) || !std::isfinite(c)) return false;
  const double mean = (a + c) / 2, diff = (a - c) / 2;
  const double r = std::hypot(diff, b);
  const double l1 = mean + r, l2 = mean - r;
  if (l2 < -1e-12 * std::max(1.0, std::abs(l1)) || !(l1 > 0)) return false;
  out.rx_m = std::sqrt(kChi2_95_2dof * l1);
  out.ry_m = std::sqrt(kChi2_95_2dof * std::max(0.0, l2));
  out.angle_deg = 0.5 * std::atan2(2 * b, a - c) * 180.0 / std::numbers::pi;
  return true;
}

std::string render_svg(const Snapshot& s, const std::string& primary) {
  std::vector<std::string> algorithms = s.algorithms();
  if (std::find(algorithms.begin(), algorithms.end(), primary) == algorithms.end()) {
    algorithms.push_back(primary);
    std::sort(algorithms.begin(), algorithms.end());
  }
  const MissionView& m = s.mission;
  Box box;
  if (has_area(m)) {
    box.add(m.area_x_min_m, m.area_y_min_m);
    box.add(m.area_x_max_m, m.area_y_max_m);
  }
  for (const auto& gd : s.gds) {
    if (gd.truth_known) box.add(gd.truth_x_m, gd.truth_y_m);
    for (const auto& [alg, e] : gd.estimates) box.add(e.x_m, e.y_m);
  }
  for (const auto& d : s.drones) {
    box.add(d.x_m, d.y_m);
    for (const auto& p : d.track) box.add(p.x_m, p.y_m);
  }
  if (box.empty()) box = Box{-50, 50, -50, 50};
  const double pad_m = std::max(5.0, 0.05 * std::max(box.x1 - box.x0, box.y1 - box.y0));
  box.x0 -= pad_m;
  box.x1 += pad_m;
  box.y0 -= pad_m;
  box.y1 += pad_m;
  const double w_m = box.x1 - box.x0, h_m = box.y1 - box.y0;
  const double px_per_m = kPlotPx / std::max(w_m, h_m);
  const double plot_w = w_m * px_per_m, plot_h = h_m * px_per_m;
  const double top = kMarginPx + 20;  // title above
  const double width = kMarginPx + plot_w + kMarginPx + kLegendPx;
  const double height = std::max(top + plot_h + kMarginPx + 30, top + 60 + 22.0 * (algorithms.size() + 6));
  const auto X = [&](double x_m) { return f1(kMarginPx + (x_m - box.x0) * px_per_m); };
  const auto Y = [&](double y_m) { return f1(top + (box.y1 - y_m) * px_per_m); };

  std::string o;
  o += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  o += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + f1(width) +
       "\" height=\"" + f1(height) + "\" viewBox=\"0 0 " + f1(width) + " " + f1(height) +
       "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  o += "<title>uavloc mission " + xml_text(m.mission_id) + "</title>\n";
  o += "<rect x=\"0\" y=\"0\" width=\"" + f1(width) + "\" height=\"" + f1(height) +
       "\" fill=\"#ffffff\"/>\n";
  o += "<text x=\"" + f1(kMarginPx) + "\" y=\"" + f1(kMarginPx) + "\" font-size=\"16\">uavloc  " +
       xml_text(m.mission_id.empty() ? "(no mission)" : m.mission_id) + "  phase " +
       std::string(to_string(m.phase)) + "  " + xml_text(format_utc(s.taken_ns)) + "</text>\n";
  // Map frame.
  o += "<rect x=\"" + f1(kMarginPx) + "\" y=\"" + f1(top) + "\" width=\"" + f1(plot_w) +
       "\" height=\"" + f1(plot_h) + "\" fill=\"#fafafa\" stroke=\"#cccccc\"/>\n";
  if (has_area(m)) {
    o += "<g id=\"area\"><rect x=\"" + X(m.area_x_min_m) + "\" y=\"" + Y(m.area_y_max_m) +
         "\" width=\"" + f1((m.area_x_max_m - m.area_x_min_m) * px_per_m) + "\" height=\"" +
         f1((m.area_y_max_m - m.area_y_min_m) * px_per_m) +
         "\" fill=\"#eef5e9\" stroke=\"#6b8e23\" stroke-dasharray=\"6 4\"/></g>\n";
  }
  // HOME is the ENU origin.
  o += "<g id=\"home\"><path d=\"M " + X(0) + " " + f1(top + (box.y1 - 0) * px_per_m - 7) +
       " l 6 10 l -12 0 z\" fill=\"none\" stroke=\"#555555\"/></g>\n";
  o += "<g id=\"drones\">\n";
  for (const auto& d : s.drones) {
    if (d.track.size() >= 2) {
      o += "<polyline fill=\"none\" stroke=\"#888888\" stroke-width=\"1\" points=\"";
      for (size_t i = 0; i < d.track.size(); ++i) {
        if (i > 0) o += ' ';
        o += X(d.track[i].x_m) + "," + Y(d.track[i].y_m);
      }
      o += "\"/>\n";
    }
    if (std::isfinite(d.x_m) && std::isfinite(d.y_m)) {
      o += "<circle cx=\"" + X(d.x_m) + "\" cy=\"" + Y(d.y_m) +
           "\" r=\"6\" fill=\"#333333\" stroke=\"#ffffff\"/>\n";
      o += "<text x=\"" + f1(kMarginPx + (d.x_m - box.x0) * px_per_m + 8) + "\" y=\"" +
           f1(top + (box.y1 - d.y_m) * px_per_m - 8) + "\" fill=\"#333333\">" +
           xml_text(d.drone_id) + "</text>\n";
    }
  }
  o += "</g>\n";
  // Estimates: error lines and markers, one group per algorithm; the robust ellipses.
  for (size_t ai = 0; ai < algorithms.size(); ++ai) {
    const std::string& alg = algorithms[ai];
    const std::string colour = colour_of(alg, ai);
    o += "<g id=\"estimates-" + xml_text(alg) + "\" stroke=\"" + colour + "\" fill=\"" + colour +
         "\">\n";
    for (const auto& gd : s.gds) {
      const auto it = gd.estimates.find(alg);
      if (it == gd.estimates.end()) continue;
      const EstimateView& e = it->second;
      if (!std::isfinite(e.x_m) || !std::isfinite(e.y_m)) continue;
      if (alg == kEllipseAlgorithm) {
        Ellipse el{};
        if (ellipse_95(e.cov_xx_m2, e.cov_xy_m2, e.cov_yy_m2, el)) {
          o += "<ellipse cx=\"" + X(e.x_m) + "\" cy=\"" + Y(e.y_m) + "\" rx=\"" +
               f1(std::max(0.5, el.rx_m * px_per_m)) + "\" ry=\"" +
               f1(std::max(0.5, el.ry_m * px_per_m)) + "\" transform=\"rotate(" +
               f1(-el.angle_deg) + " " + X(e.x_m) + " " + Y(e.y_m) +
               ")\" fill=\"" + colour + "\" fill-opacity=\"0.15\" stroke-dasharray=\"3 2\"/>\n";
        }
      }
      if (gd.truth_known) {
        o += "<line x1=\"" + X(gd.truth_x_m) + "\" y1=\"" + Y(gd.truth_y_m) + "\" x2=\"" +
             X(e.x_m) + "\" y2=\"" + Y(e.y_m) + "\" stroke-width=\"1.5\"/>\n";
      }
      const std::string opacity = e.status == EstimateStatus::kFinal ? "1" : "0.45";
      o += "<circle cx=\"" + X(e.x_m) + "\" cy=\"" + Y(e.y_m) + "\" r=\"3\" fill-opacity=\"" +
           opacity + "\"><title>" + xml_text(gd.gd_id + " " + alg + " " +
                                             std::string(to_string(e.status)) + " error " +
                                             f2(e.error_m) + " m") +
           "</title></circle>\n";
    }
    o += "</g>\n";
  }
  // Truths on top, labelled.
  o += "<g id=\"truth\" fill=\"none\" stroke=\"#000000\">\n";
  for (const auto& gd : s.gds) {
    if (!gd.truth_known) continue;
    o += "<circle cx=\"" + X(gd.truth_x_m) + "\" cy=\"" + Y(gd.truth_y_m) + "\" r=\"5\"/>\n";
    o += "<text x=\"" + f1(kMarginPx + (gd.truth_x_m - box.x0) * px_per_m + 7) + "\" y=\"" +
         f1(top + (box.y1 - gd.truth_y_m) * px_per_m + 15) + "\" fill=\"#000000\" stroke=\"none\">" +
         xml_text(gd.gd_id) + "</text>\n";
  }
  o += "</g>\n";
  // Scale bar: a round length about a fifth of the map's width, bottom left inside the frame.
  const double bar_m = nice_floor(w_m / 5);
  const double bx = kMarginPx + 10, by = top + plot_h - 12;
  o += "<g id=\"scale\"><line x1=\"" + f1(bx) + "\" y1=\"" + f1(by) + "\" x2=\"" +
       f1(bx + bar_m * px_per_m) + "\" y2=\"" + f1(by) +
       "\" stroke=\"#000000\" stroke-width=\"3\"/><text x=\"" + f1(bx) + "\" y=\"" + f1(by - 6) +
       "\">" + f2(bar_m).substr(0, f2(bar_m).size() - 3) + " m</text></g>\n";
  // Legend.
  const double lx = kMarginPx + plot_w + kMarginPx;
  double ly = top + 10;
  const auto line = [&] { ly += 22; };
  o += "<g id=\"legend\">\n<text x=\"" + f1(lx) + "\" y=\"" + f1(ly) +
       "\" font-weight=\"bold\">legend</text>\n";
  line();
  o += "<circle cx=\"" + f1(lx + 6) + "\" cy=\"" + f1(ly - 4) +
       "\" r=\"5\" fill=\"none\" stroke=\"#000000\"/><text x=\"" + f1(lx + 20) + "\" y=\"" +
       f1(ly) + "\">true GD position</text>\n";
  line();
  o += "<line x1=\"" + f1(lx) + "\" y1=\"" + f1(ly - 4) + "\" x2=\"" + f1(lx + 12) + "\" y2=\"" +
       f1(ly - 4) + "\" stroke=\"#888888\"/><circle cx=\"" + f1(lx + 6) + "\" cy=\"" +
       f1(ly - 4) + "\" r=\"4\" fill=\"#333333\"/><text x=\"" + f1(lx + 20) + "\" y=\"" + f1(ly) +
       "\">drone and its track</text>\n";
  line();
  o += "<rect x=\"" + f1(lx) + "\" y=\"" + f1(ly - 10) +
       "\" width=\"12\" height=\"10\" fill=\"#eef5e9\" stroke=\"#6b8e23\" "
       "stroke-dasharray=\"3 2\"/><text x=\"" + f1(lx + 20) + "\" y=\"" + f1(ly) +
       "\">mission area</text>\n";
  const auto summaries = summarize_all(s);
  for (size_t ai = 0; ai < algorithms.size(); ++ai) {
    const std::string& alg = algorithms[ai];
    const std::string colour = colour_of(alg, ai);
    line();
    AlgorithmSummary sum;
    if (const auto it = summaries.find(alg); it != summaries.end()) sum = it->second;
    else sum.gd_count = s.gds.size();
    o += "<line x1=\"" + f1(lx) + "\" y1=\"" + f1(ly - 4) + "\" x2=\"" + f1(lx + 12) +
         "\" y2=\"" + f1(ly - 4) + "\" stroke=\"" + colour + "\" stroke-width=\"1.5\"/><circle cx=\"" +
         f1(lx + 12) + "\" cy=\"" + f1(ly - 4) + "\" r=\"3\" fill=\"" + colour + "\"/><text x=\"" +
         f1(lx + 20) + "\" y=\"" + f1(ly) + "\">" + xml_text(alg) + (alg == primary ? "*" : "") +
         "  " + std::to_string(sum.localized) + "/" + std::to_string(sum.gd_count) +
         " localized, mean error " + f2(sum.mean_error_m) + " m</text>\n";
  }
  line();
  o += "<ellipse cx=\"" + f1(lx + 6) + "\" cy=\"" + f1(ly - 4) + "\" rx=\"7\" ry=\"4\" fill=\"" +
       colour_of(kEllipseAlgorithm, 0) + "\" fill-opacity=\"0.15\" stroke=\"" +
       colour_of(kEllipseAlgorithm, 0) + "\" stroke-dasharray=\"3 2\"/><text x=\"" +
       f1(lx + 20) + "\" y=\"" + f1(ly) + "\">" + kEllipseAlgorithm + " 95 % ellipse</text>\n";
  line();
  o += "<text x=\"" + f1(lx) + "\" y=\"" + f1(ly) +
       "\" fill=\"#555555\">* primary; faded: not final; lines: truth to estimate</text>\n";
  o += "</g>\n</svg>\n";
  return o;
}

}  // namespace uavloc::dashboard
