#include "uavloc/dashboard/json.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "uavloc/dashboard/model.hpp"
#include "uavloc/dashboard/summary.hpp"

namespace uavloc::dashboard {

namespace {

// Length of the valid UTF-8 sequence starting at s[i], or 0 if it is not one (overlong forms,
// surrogates and code points above U+10FFFF are invalid).
size_t utf8_sequence_length(std::string_view s, size_t i) {
  const auto b = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  const auto cont = [&](size_t k, unsigned lo = 0x80, unsigned hi = 0xBF) {
    return k < s.size() && b(k) >= lo && b(k) <= hi;
  };
  const unsigned c = b(i);
  if (c < 0x80) return 1;
  if (c >= 0xC2 && c <= 0xDF) return cont(i + 1) ? 2 : 0;
  if (c == 0xE0) return cont(i + 1, 0xA0, 0xBF) && cont(i + 2) ? 3 : 0;
  if ((c >= 0xE1 && c <= 0xEC) || c == 0xEE || c == 0xEF) return cont(i + 1) && cont(i + 2) ? 3 : 0;
  if (c == 0xED) return cont(i + 1, 0x80, 0x9F) && cont(i + 2) ? 3 : 0;
  if (c == 0xF0) return cont(i + 1, 0x90, 0xBF) && cont(i + 2) && cont(i + 3) ? 4 : 0;
  if (c >= 0xF1 && c <= 0xF3) return cont(i + 1) && cont(i + 2) && cont(i + 3) ? 4 : 0;
  if (c == 0xF4) return cont(i + 1, 0x80, 0x8F) && cont(i + 2) && cont(i + 3) ? 4 : 0;
  return 0;
}

}  // namespace

std::string json_quote(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 2);
  out += '"';
  for (size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0x80) {
      const size_t n = utf8_sequence_length(s, i);
      if (n == 0) {
        out += "\\ufffd";
        ++i;
      } else {
        out.append(s.substr(i, n));
        i += n;
      }
      continue;
    }
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += static_cast<char>(c);
        }
    }
    ++i;
  }
  out += '"';
  return out;
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
  return std::string(buf, r.ptr);
}

// --- JsonWriter -------------------------------------------------------------------------------

void JsonWriter::newline_indent(size_t level) {
  out_ += '\n';
  out_.append(2 * level, ' ');
}

void JsonWriter::before_value() {
  if (done_) throw std::logic_error("JsonWriter: value after the end of the document");
  if (stack_.empty()) return;
  Level& top = stack_.back();
  if (top.object) {
    if (!top.key_pending) throw std::logic_error("JsonWriter: object value without a key");
    top.key_pending = false;
    return;
  }
  if (top.count++ > 0) out_ += ',';
  newline_indent(stack_.size());
}

JsonWriter& JsonWriter::key(std::string_view k) {
  if (stack_.empty() || !stack_.back().object || stack_.back().key_pending) {
    throw std::logic_error("JsonWriter: key outside an object or twice");
  }
  Level& top = stack_.back();
  if (top.count++ > 0) out_ += ',';
  newline_indent(stack_.size());
  out_ += json_quote(k);
  out_ += ": ";
  top.key_pending = true;
  return *this;
}

JsonWriter& JsonWriter::raw(std::string_view text) {
  before_value();
  out_ += text;
  if (stack_.empty()) done_ = true;
  return *this;
}

JsonWriter& JsonWriter::begin_object() {
  before_value();
  out_ += '{';
  stack_.push_back({true});
  return *this;
}

JsonWriter& JsonWriter::begin_array() {
  before_value();
  out_ += '[';
  stack_.push_back({false});
  return *this;
}

JsonWriter& JsonWriter::end_object() {
  if (stack_.empty() || !stack_.back().object || stack_.back().key_pending) {
    throw std::logic_error("JsonWriter: end_object without a matching begin_object");
  }
  const bool empty = stack_.back().count == 0;
  stack_.pop_back();
  if (!empty) newline_indent(stack_.size());
  out_ += '}';
  if (stack_.empty()) done_ = true;
  return *this;
}

JsonWriter& JsonWriter::end_array() {
  if (stack_.empty() || stack_.back().object) {
    throw std::logic_error("JsonWriter: end_array without a matching begin_array");
  }
  const bool empty = stack_.back().count == 0;
  stack_.pop_back();
  if (!empty) newline_indent(stack_.size());
  out_ += ']';
  if (stack_.empty()) done_ = true;
  return *this;
}

JsonWriter& JsonWriter::value(std::string_view s) { return raw(json_quote(s)); }
JsonWriter& JsonWriter::value(double v) { return raw(json_number(v)); }
JsonWriter& JsonWriter::value(bool b) { return raw(b ? "true" : "false"); }

std::string JsonWriter::str() const {
  if (!done_) throw std::logic_error("JsonWriter: incomplete document");
  return out_ + "\n";
}

// --- report -----------------------------------------------------------------------------------

std::string report_json(const Snapshot& s, const ReportInfo& info) {
  JsonWriter w;
  w.begin_object();

  const MissionView& m = s.mission;
  w.key("mission").begin_object();
  w.key("mission_id").value(m.mission_id);
  w.key("phase").value(to_string(m.phase));
  w.key("altitude_m").value(m.altitude_m);
  w.key("gd_height_m").value(m.gd_height_m);
  w.key("speed_mps").value(m.speed_mps);
  w.key("gd_count").value(m.gd_count);
  w.key("eps_s_m").value(m.eps_s_m);
  w.key("gamma_d_m").value(m.gamma_d_m);
  w.key("gamma_h_m").value(m.gamma_h_m);
  w.key("stamp_ns").value(m.stamp_ns);
  w.key("known").value(m.known);
  w.key("scan_spacing_m").value(m.scan_spacing_m);
  w.key("area_x_min_m").value(m.area_x_min_m);
  w.key("area_x_max_m").value(m.area_x_max_m);
  w.key("area_y_min_m").value(m.area_y_min_m);
  w.key("area_y_max_m").value(m.area_y_max_m);
  w.end_object();

  w.key("gds").begin_array();
  for (const GdView& gd : s.gds) {
    w.begin_object();
    w.key("gd_id").value(gd.gd_id);
    w.key("truth").begin_object();
    w.key("x_m").value(gd.truth_known ? gd.truth_x_m : kNaN);
    w.key("y_m").value(gd.truth_known ? gd.truth_y_m : kNaN);
    w.key("z_m").value(gd.truth_known ? gd.truth_z_m : kNaN);
    w.end_object();
    w.key("estimates").begin_object();
    for (const auto& [alg, e] : gd.estimates) {
      w.key(alg).begin_object();
      w.key("x_m").value(e.x_m);
      w.key("y_m").value(e.y_m);
      w.key("error_m").value(e.error_m);
      w.key("bound_m").value(e.bound_m);
      if (std::isfinite(e.crb_m)) w.key("crb_m").value(e.crb_m);
      w.key("n").value(e.n);
      w.key("status").value(to_string(e.status));
      w.key("reason").value(e.reason);
      w.key("stamp_ns").value(e.stamp_ns);
      w.key("cov_xx_m2").value(e.cov_xx_m2);
      w.key("cov_xy_m2").value(e.cov_xy_m2);
      w.key("cov_yy_m2").value(e.cov_yy_m2);
      w.end_object();
    }
    w.end_object();
    w.key("last_range_ns").value(gd.last_range_ns);
    w.end_object();
  }
  w.end_array();

  w.key("summary").begin_object();
  for (const auto& [alg, sum] : summarize_all(s)) {
    w.key(alg).begin_object();
    w.key("localized").value(sum.localized);
    w.key("mean_error_m").value(sum.mean_error_m);
    w.key("median_error_m").value(sum.median_error_m);
    w.key("p95_error_m").value(sum.p95_error_m);
    w.key("max_error_m").value(sum.max_error_m);
    w.key("gds").value(sum.gd_count);
    w.key("final").value(sum.final_count);
    w.key("failed").value(sum.failed_count);
    w.key("evaluated").value(sum.evaluated);
    w.end_object();
  }
  w.end_object();

  w.key("drones").begin_array();
  for (const DroneView& d : s.drones) {
    w.begin_object();
    w.key("drone_id").value(d.drone_id);
    w.key("x_m").value(d.x_m);
    w.key("y_m").value(d.y_m);
    w.key("z_m").value(d.z_m);
    w.key("link").value(to_string(d.link));
    w.key("stamp_ns").value(d.stamp_ns);
    w.key("fix_type").value(d.fix_type);
    w.key("progress_m").value(d.progress_m);
    w.key("path_length_m").value(d.path_length_m);
    w.key("remaining_s").value(d.remaining_s);
    w.end_object();
  }
  w.end_array();

  w.key("services").begin_array();
  for (const ServiceView& sv : s.services) {
    w.begin_object();
    w.key("service").value(sv.service);
    w.key("alive").value(sv.alive);
    w.key("counters").begin_object();
    for (const auto& [name, count] : sv.counters) w.key(name).value(count);
    w.end_object();
    w.key("kind").value(sv.kind);
    w.key("state").value(to_string(sv.state));
    w.key("last_error").value(sv.last_error);
    w.key("stamp_ns").value(sv.stamp_ns);
    w.key("pid").value(sv.pid);
    w.end_object();
  }
  w.end_array();

  if (s.ignored.any()) {
    w.key("ignored").begin_object();
    w.key("unknown_gds").value(static_cast<uint64_t>(s.ignored.unknown_gds));
    w.key("unknown_algorithms").value(static_cast<uint64_t>(s.ignored.unknown_algorithms));
    w.key("samples").value(s.ignored.samples);
    w.end_object();
  }
  w.key("complete").value(is_complete(s, info.primary));
  w.key("all_localized").value(all_localized(s, info.primary));
  w.key("primary").value(info.primary);
  w.key("generated_ns").value(s.taken_ns);
  w.end_object();
  return w.str();
}

// --- atomic file write ------------------------------------------------------------------------

void write_file_atomic(const std::string& path, std::string_view content) {
  const std::string tmp = path + ".tmp";
  const auto fail = [&](const std::string& what, int err) {
    throw std::runtime_error(what + ": " + std::strerror(err));
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail("cannot create " + tmp, errno);
  size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      fail("cannot write " + tmp, err);
    }
    done += static_cast<size_t>(n);
  }
  // fsync before rename: after a crash the new name never points at an empty file.
  const int sync_rc = ::fsync(fd);
  const int sync_err = errno;
  const int close_rc = ::close(fd);
  const int close_err = errno;
  if (sync_rc != 0 || close_rc != 0) {
    ::unlink(tmp.c_str());
    fail("cannot flush " + tmp, sync_rc != 0 ? sync_err : close_err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail("cannot rename " + tmp + " to " + path, err);
  }
}

}  // namespace uavloc::dashboard
