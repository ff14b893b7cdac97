#include "uavloc/runtime/access.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace uavloc::access {

const std::vector<std::string>& topics() {
  static const std::vector<std::string> t{"DronePose",    "DroneTruth",       "RangeSample",  "GroundTruth",
                                          "MissionState", "PositionEstimate", "ServiceHealth"};
  return t;
}

namespace {

bool known_topic(const std::string& t) {
  const auto& all = topics();
  return std::find(all.begin(), all.end(), t) != all.end();
}

[[noreturn]] void fail(int line, const std::string& what) {
  throw std::invalid_argument("access table line " + std::to_string(line) + ": " + what);
}

}  // namespace

Table Table::parse(std::string_view text) {
  Table t;
  std::istringstream in{std::string(text)};
  std::string raw;
  int line = 0;
  while (std::getline(in, raw)) {
    ++line;
    if (const auto hash = raw.find('#'); hash != std::string::npos) raw.resize(hash);
    std::istringstream words(raw);
    std::string kind;
    if (!(words >> kind)) continue;  // blank or comment
    if (t.find(kind)) fail(line, "kind '" + kind + "' listed twice");
    Grant g;
    g.kind = kind;
    std::set<std::string>* into = nullptr;
    bool saw_pub = false, saw_sub = false;
    for (std::string w; words >> w;) {
      if (w == "pub:") {
        into = &g.pub;
        saw_pub = true;
      } else if (w == "sub:") {
        into = &g.sub;
        saw_sub = true;
      } else if (!into) {
        fail(line, "expected 'pub:' after the kind, got '" + w + "'");
      } else if (w == "-") {
        continue;
      } else if (w == "*") {
        into->insert(topics().begin(), topics().end());
      } else if (!known_topic(w)) {
        fail(line, "unknown topic '" + w + "'");
      } else {
        into->insert(w);
      }
    }
    if (!saw_pub || !saw_sub) fail(line, "kind '" + kind + "' needs both 'pub:' and 'sub:' (use '-' for none)");
    g.pub.insert("ServiceHealth");
    t.grants_.push_back(std::move(g));
  }
  if (t.grants_.empty()) throw std::invalid_argument("access table: no kinds");
  return t;
}

const Table& Table::builtin() {
  static const Table t = parse(embedded_table_text());
  return t;
}

const Grant* Table::find(std::string_view kind) const {
  for (const auto& g : grants_)
    if (g.kind == kind) return &g;
  return nullptr;
}

bool Table::may_publish(std::string_view kind, std::string_view topic) const {
  const Grant* g = find(kind);
  return g && g->pub.count(std::string(topic));
}

bool Table::may_subscribe(std::string_view kind, std::string_view topic) const {
  const Grant* g = find(kind);
  return g && g->sub.count(std::string(topic));
}

std::string Table::publishers_of(std::string_view topic) const {
  std::string s;
  for (const auto& g : grants_)
    if (g.pub.count(std::string(topic))) s += (s.empty() ? "" : ", ") + g.kind;
  return s;
}

std::string encode(const Identity& id) { return "uavloc kind=" + id.kind + " id=" + id.service_id; }

std::optional<Identity> decode(std::string_view ud) {
  constexpr std::string_view kPrefix = "uavloc kind=";
  if (ud.substr(0, kPrefix.size()) != kPrefix) return std::nullopt;
  ud.remove_prefix(kPrefix.size());
  const auto sp = ud.find(" id=");
  if (sp == std::string_view::npos || sp == 0) return std::nullopt;
  Identity id{std::string(ud.substr(0, sp)), std::string(ud.substr(sp + 4))};
  if (id.kind.find_first_of(" \t\n") != std::string::npos) return std::nullopt;
  return id;
}

}  // namespace uavloc::access
