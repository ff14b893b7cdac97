#include "uavloc/runtime/config.hpp"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

namespace uavloc::config {
namespace {

namespace pb = google::protobuf;

class Collector : public pb::io::ErrorCollector {
 public:
  explicit Collector(std::string origin) : origin_(std::move(origin)) {}
  void AddError(int line, pb::io::ColumnNumber column, const std::string& message) override {
    if (first_.empty()) first_ = where(line, column) + message;
  }
  void AddWarning(int, pb::io::ColumnNumber, const std::string&) override {}
  std::string where(int line, int column) const {
    // protobuf reports 0-based positions; editors count from 1.
    std::ostringstream s;
    s << origin_ << ':' << (line + 1) << ':' << (column + 1) << ": ";
    return s.str();
  }
  const std::string& first() const { return first_; }

 private:
  std::string origin_;
  std::string first_;
};

// Semantic checks with the location of the offending field.
class Validator {
 public:
  Validator(const std::string& origin, const pb::TextFormat::ParseInfoTree& tree)
      : origin_(origin), tree_(tree) {}

  // Throws for field `name` of `msg` (a sub-message at `path`, located by `tree`).
  [[noreturn]] void fail(const pb::Message& msg, const pb::TextFormat::ParseInfoTree* tree,
                         const std::string& path, const char* name, const std::string& what,
                         int index = -1) const {
    const pb::FieldDescriptor* f = msg.GetDescriptor()->FindFieldByName(name);
    int line = -1, col = -1;
    if (tree && f) {
      const auto loc = tree->GetLocation(f, f->is_repeated() ? std::max(index, 0) : -1);
      line = loc.line;
      col = loc.column;
    }
    std::ostringstream s;
    s << origin_;
    if (line >= 0) s << ':' << (line + 1) << ':' << (col + 1);
    s << ": " << (path.empty() ? "" : path + ".") << name;
    if (index >= 0) s << '[' << index << ']';
    s << ": " << what;
    throw ConfigError(s.str());
  }

  const pb::TextFormat::ParseInfoTree* nested(const pb::TextFormat::ParseInfoTree* t,
                                              const pb::Message& msg, const char* name,
                                              int index = -1) const {
    if (!t) return nullptr;
    const pb::FieldDescriptor* f = msg.GetDescriptor()->FindFieldByName(name);
    return f ? t->GetTreeForNested(f, f->is_repeated() ? std::max(index, 0) : -1) : nullptr;
  }

  // Every number set anywhere in the config finite, every string printable UTF-8 (a NaN compares
  // false with everything, so the range checks below alone would let it through).
  void check_values(const pb::Message& msg, const pb::TextFormat::ParseInfoTree* t, const std::string& path) const {
    const pb::Reflection* r = msg.GetReflection();
    std::vector<const pb::FieldDescriptor*> fields;
    r->ListFields(msg, &fields);
    for (const pb::FieldDescriptor* f : fields) {
      const int n = f->is_repeated() ? r->FieldSize(msg, f) : 1;
      for (int i = 0; i < n; ++i) {
        const int idx = f->is_repeated() ? i : -1;
        const char* name = f->name().c_str();
        switch (f->cpp_type()) {
          case pb::FieldDescriptor::CPPTYPE_DOUBLE: {
            const double v = f->is_repeated() ? r->GetRepeatedDouble(msg, f, i) : r->GetDouble(msg, f);
            if (!std::isfinite(v)) fail(msg, t, path, name, "must be a finite number", idx);
            break;
          }
          case pb::FieldDescriptor::CPPTYPE_FLOAT: {
            const float v = f->is_repeated() ? r->GetRepeatedFloat(msg, f, i) : r->GetFloat(msg, f);
            if (!std::isfinite(v)) fail(msg, t, path, name, "must be a finite number", idx);
            break;
          }
          case pb::FieldDescriptor::CPPTYPE_STRING: {
            std::string scratch;
            const std::string& v =
                f->is_repeated() ? r->GetRepeatedStringReference(msg, f, i, &scratch) : r->GetStringReference(msg, f, &scratch);
            if (!printable_utf8(v)) fail(msg, t, path, name, "must be printable UTF-8 text (no control characters)", idx);
            break;
          }
          case pb::FieldDescriptor::CPPTYPE_MESSAGE: {
            const pb::Message& sub = f->is_repeated() ? r->GetRepeatedMessage(msg, f, i) : r->GetMessage(msg, f);
            const auto* st = t ? t->GetTreeForNested(f, f->is_repeated() ? i : -1) : nullptr;
            std::string sub_path = (path.empty() ? "" : path + ".") + f->name();
            if (idx >= 0) sub_path += "[" + std::to_string(idx) + "]";
            check_values(sub, st, sub_path);
            break;
          }
          default: break;
        }
      }
    }
  }

  static bool printable_utf8(const std::string& s) {
    for (size_t i = 0; i < s.size();) {
      const auto c = static_cast<unsigned char>(s[i]);
      size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
      if (len == 0 || i + len > s.size()) return false;
      if (len == 1 && (c < 0x20 || c == 0x7F)) return false;
      uint32_t cp = len == 1 ? c : c & (0x7F >> len);
      for (size_t k = 1; k < len; ++k) {
        const auto cc = static_cast<unsigned char>(s[i + k]);
        if ((cc >> 6) != 0x2) return false;
        cp = cp << 6 | (cc & 0x3F);
      }
      // Overlong forms, surrogates, beyond U+10FFFF.
      if ((len == 2 && cp < 0x80) || (len == 3 && cp < 0x800) || (len == 4 && cp < 0x10000) ||
          (cp >= 0xD800 && cp <= 0xDFFF) || cp > 0x10FFFF)
        return false;
      i += len;
    }
    return true;
  }

  void run(StationConfig& c) const {
    const auto* root = &tree_;
    check_values(c, root, "");
    if (!c.has_home()) fail(c, root, "", "home", "required (HOME: lat_deg, lon_deg, alt_m)");
    const auto& home = c.home();
    const auto* th = nested(root, c, "home");
    if (!home.has_lat_deg() || std::abs(home.lat_deg()) > 90)
      fail(home, th, "home", "lat_deg", "required, in [-90, 90]");
    if (!home.has_lon_deg() || std::abs(home.lon_deg()) > 180)
      fail(home, th, "home", "lon_deg", "required, in [-180, 180]");
    if (!std::isfinite(home.alt_m())) fail(home, th, "home", "alt_m", "must be finite");

    const auto& m = c.mission();
    const auto* tm = nested(root, c, "mission");
    if (!(m.altitude_m() > 0)) fail(m, tm, "mission", "altitude_m", "must be > 0");
    if (!(m.gd_height_m() >= 0)) fail(m, tm, "mission", "gd_height_m", "must be >= 0");
    if (!(m.speed_mps() > 0)) fail(m, tm, "mission", "speed_mps", "must be > 0");
    if (!(m.scan_spacing_m() > 0)) fail(m, tm, "mission", "scan_spacing_m", "must be > 0");
    if (!(m.waypoint_interval_m() > 0))
      fail(m, tm, "mission", "waypoint_interval_m", "must be > 0");
    if (!(m.climb_rate_mps() > 0)) fail(m, tm, "mission", "climb_rate_mps", "must be > 0");
    if (m.mission_id().empty() || m.mission_id().size() > 31)
      fail(m, tm, "mission", "mission_id", "must have 1..31 characters");
    const auto& a = m.area();
    const auto* ta = nested(tm, m, "area");
    if (!(a.x_min_m() < a.x_max_m())) fail(a, ta, "mission.area", "x_max_m", "must be > x_min_m");
    if (!(a.y_min_m() < a.y_max_m())) fail(a, ta, "mission.area", "y_max_m", "must be > y_min_m");

    const auto& e = c.error_model();
    const auto* te = nested(root, c, "error_model");
    if (!(e.eps_s_m() >= 0)) fail(e, te, "error_model", "eps_s_m", "must be >= 0");
    if (e.has_gamma_d_m() && !(e.gamma_d_m() >= 0))
      fail(e, te, "error_model", "gamma_d_m", "must be >= 0");
    if (e.has_gamma_h_m() && !(e.gamma_h_m() >= 0))
      fail(e, te, "error_model", "gamma_h_m", "must be >= 0");
    if (!(e.los_range_m() > 0)) fail(e, te, "error_model", "los_range_m", "must be > 0");
    if (!(e.nlos_range_m() > 0 && e.nlos_range_m() <= e.los_range_m()))
      fail(e, te, "error_model", "nlos_range_m", "must be in (0, los_range_m]");

    if (c.gd_size() == 0) fail(c, root, "", "gd", "at least one ground device is required");
    std::map<std::string, int> ids;
    std::map<uint32_t, int> addrs;
    for (int i = 0; i < c.gd_size(); ++i) {
      const auto& g = c.gd(i);
      const auto* tg = nested(root, c, "gd", i);
      const std::string path = "gd[" + std::to_string(i) + "]";
      if (g.id().empty() || g.id().size() > 31) fail(g, tg, path, "id", "must have 1..31 characters");
      if (!g.has_uwb_address()) fail(g, tg, path, "uwb_address", "required (16-bit UWB short address)");
      if (g.uwb_address() > 0xFFFF) fail(g, tg, path, "uwb_address", "must fit in 16 bits");
      if (!g.has_x_m()) fail(g, tg, path, "x_m", "required");
      if (!g.has_y_m()) fail(g, tg, path, "y_m", "required");
      if (auto [it, fresh] = ids.emplace(g.id(), i); !fresh)
        fail(g, tg, path, "id", "duplicate id '" + g.id() + "' (also gd[" + std::to_string(it->second) + "])");
      if (auto [it, fresh] = addrs.emplace(g.uwb_address(), i); !fresh) {
        char hex[16];
        std::snprintf(hex, sizeof hex, "0x%04X", g.uwb_address());
        fail(g, tg, path, "uwb_address",
             std::string("duplicate address ") + hex + " (also " + c.gd(it->second).id() + ")");
      }
    }

    std::map<std::string, int> drones;
    for (int i = 0; i < c.drone_size(); ++i) {
      const auto& d = c.drone(i);
      const auto* td = nested(root, c, "drone", i);
      const std::string path = "drone[" + std::to_string(i) + "]";
      if (d.id().empty() || d.id().size() > 31) fail(d, td, path, "id", "must have 1..31 characters");
      if (!drones.emplace(d.id(), i).second) fail(d, td, path, "id", "duplicate drone id '" + d.id() + "'");
      if (d.mavlink_url().empty()) fail(d, td, path, "mavlink_url", "must not be empty");
      if (!(d.uwb_latency_ms() >= 0)) fail(d, td, path, "uwb_latency_ms", "must be >= 0");
      if (d.sysid() > 255) fail(d, td, path, "sysid", "must be 0..255");
    }

    const auto& l = c.localizer();
    const auto* tl = nested(root, c, "localizer");
    if (!(l.max_pose_gap_s() > 0)) fail(l, tl, "localizer", "max_pose_gap_s", "must be > 0");
    if (!(l.pose_buffer_s() > 0)) fail(l, tl, "localizer", "pose_buffer_s", "must be > 0");
    if (!(l.provisional_period_s() > 0))
      fail(l, tl, "localizer", "provisional_period_s", "must be > 0");
    if (!(l.final_grace_s() >= 0)) fail(l, tl, "localizer", "final_grace_s", "must be >= 0");
    if (c.dds().domain_id() > 232) fail(c.dds(), nested(root, c, "dds"), "dds", "domain_id", "must be 0..232");
  }

 private:
  std::string origin_;
  const pb::TextFormat::ParseInfoTree& tree_;
};

// The paper's (gamma_d, gamma_h) per altitude, interpolated linearly and clamped at the ends.
std::pair<double, double> paper_gammas(double h) {
  static constexpr double hs[] = {10, 20, 30}, gd[] = {0.6, 0.8, 1.2}, gh[] = {0.1, 0.15, 0.2};
  if (h <= hs[0]) return {gd[0], gh[0]};
  if (h >= hs[2]) return {gd[2], gh[2]};
  const int i = h < hs[1] ? 0 : 1;
  const double t = (h - hs[i]) / (hs[i + 1] - hs[i]);
  return {gd[i] + t * (gd[i + 1] - gd[i]), gh[i] + t * (gh[i + 1] - gh[i])};
}

}  // namespace

StationConfig parse(std::string_view text, const std::string& origin) {
  StationConfig c;
  Collector errors(origin);
  pb::TextFormat::Parser parser;
  pb::TextFormat::ParseInfoTree tree;
  parser.RecordErrorsTo(&errors);
  parser.WriteLocationsTo(&tree);
  if (!parser.ParseFromString(std::string(text), &c)) {
    throw ConfigError(errors.first().empty() ? origin + ": cannot parse" : errors.first());
  }
  if (c.drone_size() == 0) c.add_drone();  // one default drone
  Validator(origin, tree).run(c);
  return c;
}

StationConfig load(const std::string& path) {
  if (path.empty()) return parse(embedded_default_text(), std::string(kEmbeddedName));
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open config file");
  std::ostringstream s;
  s << in.rdbuf();
  return parse(s.str(), path);
}

double gamma_d_m(const StationConfig& c) {
  return c.error_model().has_gamma_d_m() ? c.error_model().gamma_d_m()
                                         : paper_gammas(c.mission().altitude_m()).first;
}

double gamma_h_m(const StationConfig& c) {
  return c.error_model().has_gamma_h_m() ? c.error_model().gamma_h_m()
                                         : paper_gammas(c.mission().altitude_m()).second;
}

const Drone* find_drone(const StationConfig& c, std::string_view id) {
  for (const Drone& d : c.drone())
    if (d.id() == id) return &d;
  return nullptr;
}

double gd_height_m(const StationConfig& c, const GroundDevice& gd) {
  return gd.has_z_m() ? gd.z_m() : c.mission().gd_height_m();
}

}  // namespace uavloc::config
