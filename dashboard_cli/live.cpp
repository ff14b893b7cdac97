#include "uavloc/dashboard/live.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "uavloc/dashboard/summary.hpp"
#include "uavloc/dashboard/table.hpp"

namespace uavloc::dashboard {

namespace {

// SGR codes.
constexpr const char* kBold = "1";
constexpr const char* kDim = "2";
constexpr const char* kRed = "31";
constexpr const char* kGreen = "32";
constexpr const char* kYellow = "33";
constexpr const char* kCyan = "36";
constexpr const char* kReverse = "7";

// At most `width` visible characters of plain text; a cut string ends in '~'.
std::string cut(std::string_view s, size_t width) {
  std::string c = printable(s);
  if (visible_width(c) <= width) return c;
  if (width == 0) return {};
  std::string out;
  size_t shown = 0;
  for (size_t i = 0; i < c.size();) {
    size_t len = 1;
    const auto u = static_cast<unsigned char>(c[i]);
    if (u >= 0xC0) {
      while (i + len < c.size() && (static_cast<unsigned char>(c[i + len]) & 0xC0) == 0x80) ++len;
    }
    if (shown + 1 > width - 1) break;
    out.append(c, i, len);
    ++shown;
    i += len;
  }
  return out + "~";
}

std::string pad_right(std::string_view s, size_t width) {
  std::string c = cut(s, width);
  return c + std::string(width - visible_width(c), ' ');
}

std::string pad_left(std::string_view s, size_t width) {
  std::string c = cut(s, width);
  return std::string(width - visible_width(c), ' ') + c;
}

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

std::string duration(double s) {
  if (!std::isfinite(s) || s < 0) return "-";
  const long t = std::lround(s);
  char buf[32];
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
  else std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
  return buf;
}

// The first `width` visible characters of a line that may hold escape sequences (kept whole; a
// reset is appended when any was kept, so a cut never leaves a colour on).
std::string clip(const std::string& line, size_t width) {
  if (visible_width(line) <= width) return line;
  std::string out;
  size_t shown = 0;
  bool escapes = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const auto u = static_cast<unsigned char>(line[i]);
    if (u == 0x1b && i + 1 < line.size() && line[i + 1] == '[') {
      size_t j = i + 2;
      while (j < line.size() && !(line[j] >= 0x40 && line[j] <= 0x7e)) ++j;
      out.append(line, i, j + 1 - i);
      escapes = true;
      i = j;
      continue;
    }
    if ((u & 0xC0) != 0x80) {
      if (shown == width) break;
      ++shown;
    }
    out += line[i];
  }
  return escapes ? out + "\x1b[0m" : out;
}

struct Painter {
  bool on;
  std::string operator()(std::string_view text, const char* code) const {
    if (!on || text.empty()) return std::string(text);
    return std::string("\x1b[") + code + "m" + std::string(text) + "\x1b[0m";
  }
};

char status_letter(const GdView& gd, const std::string& alg) {
  const auto it = gd.estimates.find(alg);
  if (it == gd.estimates.end()) return ' ';
  switch (it->second.status) {
    case EstimateStatus::kFinal: return 'F';
    case EstimateStatus::kProvisional: return 'p';
    case EstimateStatus::kInsufficient: return '.';
    case EstimateStatus::kFailed: return 'x';
  }
  return '?';
}

const char* status_colour(char c) {
  switch (c) {
    case 'F': return kGreen;
    case 'p': return kYellow;
    case 'x': return kRed;
    default: return kDim;
  }
}

std::string fix_name(int fix_type) {
  switch (fix_type) {
    case 0: return "none";
    case 1: return "nofix";
    case 2: return "2D";
    case 3: return "3D";
    case 4: return "DGPS";
    case 5: return "RTKfl";
    case 6: return "RTK";
    default: return std::to_string(fix_type);
  }
}

double age_s(const Snapshot& s, int64_t stamp_ns) {
  const int64_t now = s.data_now_ns();
  if (stamp_ns == 0 || now == 0) return kNaN;
  return static_cast<double>(std::max<int64_t>(0, now - stamp_ns)) * 1e-9;
}

const EstimateView* estimate_of(const GdView& gd, const std::string& alg) {
  const auto it = gd.estimates.find(alg);
  return it == gd.estimates.end() ? nullptr : &it->second;
}

std::string shown_algorithm(const LiveOptions& opt) {
  return opt.map_algorithm.empty() ? opt.primary : opt.map_algorithm;
}

// --- sections (plain widths <= kLeftPaneWidth unless noted) ------------------------------------

std::string header_line(const Snapshot& s, const LiveOptions& opt, const Painter& p) {
  const std::string left = "uavloc " + (s.mission.mission_id.empty() ? std::string("(no mission)")
                                                                      : cut(s.mission.mission_id, 16)) +
                           " ";
  const std::string phase(to_string(s.mission.phase));
  const std::string utc = format_utc(s.data_now_ns() != 0 ? s.data_now_ns() : s.taken_ns);
  const std::string clock = utc.size() >= 19 ? utc.substr(11, 8) + "Z" : utc;  // hh:mm:ssZ
  const std::string mid = "  " + clock + "  alg " + shown_algorithm(opt) + "  sort " +
                          std::string(to_string(opt.sort));
  const std::string keys = "  [q]uit [a]lg [s]ort [m]ap";
  const std::string plain = left + phase + mid;
  if (visible_width(plain) > opt.width) return cut(plain, opt.width);  // no colour when cut
  const char* pc = s.mission.phase == MissionPhase::kDone     ? kGreen
                   : s.mission.phase == MissionPhase::kFlying ? kCyan
                                                               : kYellow;
  const bool with_keys = visible_width(plain + keys) <= opt.width;
  return p(left, kBold) + p(phase, pc) + mid + (with_keys ? p(keys, kDim) : std::string());
}

std::vector<std::string> drone_lines(const Snapshot& s, size_t width, const Painter& p) {
  std::vector<std::string> out;
  if (s.drones.empty()) {
    out.push_back(p("no drone pose yet", kDim));
    return out;
  }
  for (const auto& d : s.drones) {
    std::string head = pad_right(d.drone_id, 7) + " x" + pad_left(num(d.x_m, 1, 6), 6) + " y" +
                       pad_left(num(d.y_m, 1, 6), 6) + " alt" + pad_left(num(d.z_m, 1, 5), 5) +
                       " link ";
    const std::string link(to_string(d.link));
    const std::string gps = " GPS " + pad_right(fix_name(d.fix_type), 5);
    const double frac = d.path_length_m > 0 ? d.progress_m / d.path_length_m : kNaN;
    const std::string pct =
        std::isfinite(frac) ? pad_left(std::to_string(std::lround(100 * std::clamp(frac, 0.0, 1.0))) + "%", 5)
                            : "   -%";
    const std::string left = " " + pad_left(duration(d.remaining_s), 5) + " left";
    const size_t fixed = visible_width(head) + 4 + visible_width(gps) + 1 + 5 + visible_width(left);
    std::string line = head + p(pad_right(link, 4), d.link == LinkState::kOk ? kGreen : kRed) +
                       p(gps, d.fix_type >= 3 ? "0" : kRed);
    if (width >= fixed + 6) {
      line += " " + p(progress_bar(frac, width - fixed), kCyan) + pct + left;
    } else if (width >= fixed - 1 - visible_width(left)) {
      line += " " + pct;
    }
    out.push_back(line);
  }
  return out;
}

std::vector<std::string> gd_lines(const Snapshot& s, const LiveOptions& opt,
                                  const std::vector<std::string>& algs, const Painter& p) {
  const std::string shown = shown_algorithm(opt);
  const size_t status_w = std::max<size_t>(6, std::min<size_t>(algs.size(), 12));
  std::vector<std::string> out;
  out.push_back(p(pad_right("GD", 6) + pad_left("true x", 7) + pad_left("true y", 7) +
                      pad_left("est x", 7) + pad_left("est y", 7) + pad_left("error", 7) +
                      pad_left("bound", 6) + pad_left("n", 6) + " " + pad_right("status", status_w) +
                      pad_left("last", 6),
                  kBold));
  std::vector<const GdView*> rows;
  for (const auto& gd : s.gds) rows.push_back(&gd);
  const auto err = [&](const GdView* g) {
    const EstimateView* e = estimate_of(*g, shown);
    return e != nullptr && std::isfinite(e->error_m) ? e->error_m : -1.0;
  };
  const auto age = [&](const GdView* g) {
    const double a = age_s(s, g->last_range_ns);
    return std::isfinite(a) ? a : -1.0;
  };
  // Worst first for error and age; unknown values last; ties keep the natural id order.
  if (opt.sort == SortKey::kError) {
    std::stable_sort(rows.begin(), rows.end(),
                     [&](const GdView* a, const GdView* b) { return err(a) > err(b); });
  } else if (opt.sort == SortKey::kAge) {
    std::stable_sort(rows.begin(), rows.end(),
                     [&](const GdView* a, const GdView* b) { return age(a) > age(b); });
  }
  for (const GdView* g : rows) {
    const EstimateView* e = estimate_of(*g, shown);
    std::string line = pad_right(g->gd_id, 6);
    line += pad_left(g->truth_known ? num(g->truth_x_m, 1, 6) : "-", 7);
    line += pad_left(g->truth_known ? num(g->truth_y_m, 1, 6) : "-", 7);
    line += pad_left(e ? num(e->x_m, 1, 6) : "-", 7);
    line += pad_left(e ? num(e->y_m, 1, 6) : "-", 7);
    const std::string err_text = pad_left(e ? num(e->error_m, 2, 6) : "-", 7);
    const bool over = e && std::isfinite(e->bound_m) && std::isfinite(e->error_m) &&
                      e->error_m > e->bound_m;
    line += over ? p(err_text, kRed) : err_text;
    line += pad_left(e ? num(e->bound_m, 2, 5) : "-", 6);
    line += pad_left(e ? std::to_string(e->n) : "-", 6);
    line += " ";
    size_t used = 0;
    for (const auto& alg : algs) {
      if (used == status_w) break;
      const char c = status_letter(*g, alg);
      line += p(std::string(1, c), status_colour(c));
      ++used;
    }
    line += std::string(status_w - used, ' ');
    line += pad_left(num(age_s(s, g->last_range_ns), 1, 5), 6);
    out.push_back(line);
  }
  if (rows.empty()) out.push_back(p("no GroundTruth or estimates yet", kDim));
  return out;
}

std::vector<std::string> summary_lines(const Snapshot& s, const std::vector<std::string>& algs,
                                       size_t width, const Painter& p) {
  const auto sums = summarize_all(s);
  const size_t label_w = 11, col_w = 7;
  const size_t cols = std::min(algs.size(), width > label_w ? (width - label_w) / col_w : 0);
  std::vector<std::string> out(6);
  out[0] = pad_right("algorithm", label_w);
  out[1] = pad_right("localized", label_w);
  out[2] = pad_right("mean m", label_w);
  out[3] = pad_right("median m", label_w);
  out[4] = pad_right("p95 m", label_w);
  out[5] = pad_right("max m", label_w);
  std::string head;
  for (size_t i = 0; i < cols; ++i) {
    AlgorithmSummary sum;
    if (const auto it = sums.find(algs[i]); it != sums.end()) sum = it->second;
    else sum.gd_count = s.gds.size();
    head += pad_left(algs[i], col_w);
    out[1] += pad_left(std::to_string(sum.localized) + "/" + std::to_string(sum.gd_count), col_w);
    out[2] += pad_left(num(sum.mean_error_m, 2, col_w - 1), col_w);
    out[3] += pad_left(num(sum.median_error_m, 2, col_w - 1), col_w);
    out[4] += pad_left(num(sum.p95_error_m, 2, col_w - 1), col_w);
    out[5] += pad_left(num(sum.max_error_m, 2, col_w - 1), col_w);
  }
  out[0] = p(out[0] + head, kBold);
  return out;
}

std::vector<std::string> service_lines(const Snapshot& s, size_t width, const Painter& p) {
  std::vector<std::string> out;
  if (s.services.empty()) out.push_back(p("no service health yet", kDim));
  for (const auto& sv : s.services) {
    std::string rest = " " + pad_right(sv.service, 24) + " " +
                       pad_right(std::string(to_string(sv.state)), 8);
    for (const auto& [name, count] : sv.counters) rest += " " + name + "=" + std::to_string(count);
    if (!sv.last_error.empty()) rest += " err: " + sv.last_error;
    const std::string mark = sv.alive ? "alive" : "DEAD ";
    const bool degraded = sv.state == ServiceState::kDegraded;
    out.push_back(p(mark, sv.alive ? kGreen : kRed) +
                  (degraded ? p(cut(rest, width - 5), kYellow) : cut(rest, width - 5)));
  }
  return out;
}

}  // namespace

std::string_view to_string(SortKey k) {
  switch (k) {
    case SortKey::kId: return "id";
    case SortKey::kError: return "error";
    case SortKey::kAge: return "age";
  }
  return "id";
}

size_t visible_width(std::string_view s) {
  size_t n = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const auto u = static_cast<unsigned char>(s[i]);
    if (u == 0x1b && i + 1 < s.size() && s[i + 1] == '[') {  // CSI ... final byte 0x40-0x7e
      i += 2;
      while (i < s.size() && !(s[i] >= 0x40 && s[i] <= 0x7e)) ++i;
      continue;
    }
    if ((u & 0xC0) == 0x80) continue;  // UTF-8 continuation
    ++n;
  }
  return n;
}

std::string progress_bar(double fraction, size_t width) {
  width = std::max<size_t>(width, 3);
  const size_t inner = width - 2;
  size_t filled = 0;
  if (std::isfinite(fraction)) {
    filled = static_cast<size_t>(std::floor(std::clamp(fraction, 0.0, 1.0) * static_cast<double>(inner) + 1e-9));
  }
  return "[" + std::string(filled, '#') + std::string(inner - filled, '-') + "]";
}

std::vector<std::string> live_algorithms(const Snapshot& s, const std::string& primary) {
  std::vector<std::string> algs = s.algorithms();
  if (std::find(algs.begin(), algs.end(), primary) == algs.end()) {
    algs.push_back(primary);
    std::sort(algs.begin(), algs.end());
  }
  return algs;
}

std::vector<std::string> render_map(const Snapshot& s, const std::string& algorithm, size_t width,
                                    size_t height, bool colour) {
  const Painter p{colour};
  std::vector<std::string> out;
  if (width < 8 || height < 4) return out;
  out.push_back(p(cut("map " + algorithm + "  o true + est @ drone", width), kBold));
  const size_t cols = width - 2, rows = height - 3;  // caption, top and bottom border
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  const auto add = [&](double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  };
  if (has_area(s.mission)) {
    add(s.mission.area_x_min_m, s.mission.area_y_min_m);
    add(s.mission.area_x_max_m, s.mission.area_y_max_m);
  }
  for (const auto& gd : s.gds) {
    if (gd.truth_known) add(gd.truth_x_m, gd.truth_y_m);
    if (const EstimateView* e = estimate_of(gd, algorithm)) add(e->x_m, e->y_m);
  }
  for (const auto& d : s.drones) add(d.x_m, d.y_m);
  if (!(x1 >= x0)) x0 = -50, x1 = 50, y0 = -50, y1 = 50;
  // A cell is about twice as tall as wide: metres per row = 2 x metres per column.
  const double w_m = std::max(x1 - x0, 1.0), h_m = std::max(y1 - y0, 1.0);
  const double m_per_col =
      std::max(w_m / static_cast<double>(std::max<size_t>(cols - 1, 1)),
               h_m / (2.0 * static_cast<double>(std::max<size_t>(rows - 1, 1))));
  const double m_per_row = 2 * m_per_col;
  const double cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  std::vector<std::string> grid(rows, std::string(cols, ' '));
  const auto cell = [&](double x, double y, size_t& c, size_t& r) {
    if (!std::isfinite(x) || !std::isfinite(y)) return false;
    const double fc = (x - cx) / m_per_col + static_cast<double>(cols - 1) / 2;
    const double fr = (cy - y) / m_per_row + static_cast<double>(rows - 1) / 2;
    if (fc < -0.5 || fr < -0.5) return false;
    c = static_cast<size_t>(std::lround(fc));
    r = static_cast<size_t>(std::lround(fr));
    return c < cols && r < rows;
  };
  size_t c = 0, r = 0;
  for (const auto& d : s.drones) {
    for (const auto& pt : d.track) {
      if (cell(pt.x_m, pt.y_m, c, r)) grid[r][c] = '.';
    }
  }
  for (const auto& gd : s.gds) {
    if (gd.truth_known && cell(gd.truth_x_m, gd.truth_y_m, c, r)) grid[r][c] = 'o';
  }
  for (const auto& gd : s.gds) {
    const EstimateView* e = estimate_of(gd, algorithm);
    if (e != nullptr && cell(e->x_m, e->y_m, c, r)) grid[r][c] = grid[r][c] == 'o' ? '*' : '+';
  }
  for (const auto& d : s.drones) {
    if (cell(d.x_m, d.y_m, c, r)) grid[r][c] = '@';
  }
  const std::string border = "+" + std::string(cols, '-') + "+";
  out.push_back(p(border, kDim));
  for (const auto& row : grid) {
    std::string line = p("|", kDim);
    if (!colour) {
      line += row;
    } else {
      for (char ch : row) {
        const char* code = ch == 'o' ? kGreen : ch == '+' ? kYellow : ch == '*' ? kGreen
                           : ch == '@' ? kCyan : ch == '.' ? kDim : nullptr;
        line += code ? p(std::string(1, ch), code) : std::string(1, ch);
      }
    }
    out.push_back(line + p("|", kDim));
  }
  out.push_back(p(border, kDim));
  return out;
}

std::vector<std::string> render_live(const Snapshot& s, const LiveOptions& opt) {
  const Painter p{opt.colour};
  const size_t width = std::max<size_t>(opt.width, 20);
  const size_t height = std::max<size_t>(opt.height, 3);
  const std::vector<std::string> algs = live_algorithms(s, opt.primary);

  std::vector<std::string> top;
  top.push_back(header_line(s, opt, p));
  for (auto& l : drone_lines(s, width, p)) top.push_back(std::move(l));

  if (opt.full_map) {
    std::vector<std::string> frame = top;
    const size_t map_h = height > frame.size() ? height - frame.size() : 0;
    for (auto& l : render_map(s, shown_algorithm(opt), width, map_h, opt.colour)) {
      frame.push_back(std::move(l));
    }
    if (frame.size() > height) frame.resize(height);
    for (auto& l : frame) l = clip(l, width);
    return frame;
  }

  const bool side_map = width >= kMapMinWidth;
  const size_t left_w = side_map ? kLeftPaneWidth : width;
  std::vector<std::string> left;
  for (auto& l : gd_lines(s, opt, algs, p)) left.push_back(std::move(l));
  for (auto& l : summary_lines(s, algs, left_w, p)) left.push_back(std::move(l));
  for (auto& l : service_lines(s, side_map ? width : left_w, p)) left.push_back(std::move(l));

  std::vector<std::string> frame = top;
  const size_t body_h = height > top.size() ? height - top.size() : 0;
  if (left.size() > body_h && body_h > 0) {
    const size_t dropped = left.size() - (body_h - 1);
    left.resize(body_h - 1);
    left.push_back(p("... " + std::to_string(dropped) + " more lines: enlarge the terminal", kReverse));
  } else if (body_h == 0) {
    left.clear();
  }
  if (side_map) {
    // The map beside the GD table and the summary (the service lines are full width below).
    const size_t gd_and_summary = std::min(left.size(), s.gds.size() + 1 + 6 + (s.gds.empty() ? 1 : 0));
    const size_t map_w = width - kLeftPaneWidth - 1;
    const size_t map_h = std::min(gd_and_summary, map_w / 2 + 3);
    const std::vector<std::string> map = render_map(s, shown_algorithm(opt), map_w, map_h, opt.colour);
    for (size_t i = 0; i < left.size(); ++i) {
      if (i < map.size()) {
        frame.push_back(left[i] + std::string(kLeftPaneWidth - std::min(kLeftPaneWidth, visible_width(left[i])) + 1, ' ') + map[i]);
      } else {
        frame.push_back(left[i]);
      }
    }
  } else {
    for (auto& l : left) frame.push_back(std::move(l));
  }
  if (frame.size() > height) frame.resize(height);
  for (auto& l : frame) l = clip(l, width);
  return frame;
}

KeyAction apply_key(char key, const Snapshot& s, LiveOptions& opt) {
  switch (key) {
    case 'q':
    case 'Q': return KeyAction::kQuit;
    case 'a':
    case 'A': {
      const std::vector<std::string> algs = live_algorithms(s, opt.primary);
      const std::string cur = shown_algorithm(opt);
      auto it = std::find(algs.begin(), algs.end(), cur);
      size_t i = it == algs.end() ? 0 : static_cast<size_t>(it - algs.begin());
      i = key == 'a' ? (i + 1) % algs.size() : (i + algs.size() - 1) % algs.size();
      opt.map_algorithm = algs[i];
      return KeyAction::kChanged;
    }
    case 's':
    case 'S':
      opt.sort = opt.sort == SortKey::kId      ? SortKey::kError
                 : opt.sort == SortKey::kError ? SortKey::kAge
                                               : SortKey::kId;
      return KeyAction::kChanged;
    case 'm':
    case 'M': opt.full_map = !opt.full_map; return KeyAction::kChanged;
    default: return KeyAction::kNone;
  }
}

}  // namespace uavloc::dashboard
