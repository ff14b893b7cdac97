#include "uavloc/recording/summary.hpp"

#include <charconv>
#include <cstdio>
#include <ctime>

namespace uavloc::recording {

namespace {

const char* phase_name(MissionPhase p) {
  switch (p) {
    case PHASE_PLANNED:
      return "planned";
    case PHASE_FLYING:
      return "flying";
    case PHASE_DONE:
      return "done";
    default:
      return "?";
  }
}

const char* state_name(ServiceState s) {
  switch (s) {
    case SERVICE_STARTING:
      return "starting";
    case SERVICE_RUNNING:
      return "running";
    case SERVICE_DEGRADED:
      return "degraded";
    case SERVICE_STOPPING:
      return "stopping";
    default:
      return "?";
  }
}

std::string utc(int64_t ns) {
  const std::time_t t = static_cast<std::time_t>(ns / 1'000'000'000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string quote(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += ch;  // ids are ASCII; other UTF-8 passes through
        }
    }
  }
  return out + "\"";
}

std::string number(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

template <class Map, class Fn>
std::string object(const Map& m, Fn value) {
  std::string out = "{";
  bool first = true;
  for (const auto& [k, v] : m) {
    out += (first ? "" : ", ") + quote(k) + ": " + value(k, v);
    first = false;
  }
  return out + "}";
}

}  // namespace

void SeqRange::add(uint32_t seq) {
  if (records == 0) {
    first = last = seq;
  } else {
    first = std::min(first, seq);
    last = std::max(last, seq);
  }
  ++records;
}

uint64_t SeqRange::gaps() const {
  if (records == 0) return 0;
  const uint64_t span = uint64_t{last} - first + 1;
  return span > records ? span - records : 0;
}

Summary summarize(Reader& reader) {
  Summary s;
  s.path = reader.path();
  s.header = reader.header();
  for (const auto& t : all_topics()) s.records_per_topic[t] = 0;
  Record r;
  while (reader.next(r)) {
    if (s.records == 0) s.first_receive_ns = r.receive_ns();
    s.last_receive_ns = std::max(s.last_receive_ns, r.receive_ns());
    ++s.records;
    ++s.records_per_topic[r.topic()];
    switch (r.sample_case()) {
      case Record::kDronePose:
        s.drones[r.drone_pose().drone_id()].poses.add(r.drone_pose().seq());
        break;
      case Record::kDroneTruth:
        s.drones[r.drone_truth().drone_id()].truth.add(r.drone_truth().seq());
        break;
      case Record::kRangeSample:
        s.drones[r.range_sample().drone_id()].ranges.add(r.range_sample().seq());
        ++s.ranges_per_gd[r.range_sample().gd_id()];
        s.gds.insert(r.range_sample().gd_id());
        break;
      case Record::kGroundTruth:
        s.gds.insert(r.ground_truth().gd_id());
        break;
      case Record::kMissionState: {
        const char* p = phase_name(r.mission_state().phase());
        s.mission_id = r.mission_state().mission_id();
        if (s.mission_phases.empty() || s.mission_phases.back() != p)
          s.mission_phases.emplace_back(p);
        break;
      }
      case Record::kServiceHealth: {
        const auto& h = r.service_health();
        auto& out = s.services[h.service_id()];
        out.kind = h.kind();
        out.state = state_name(h.state());
        out.counters.clear();
        for (const auto& c : h.counters()) out.counters[c.name()] = c.value();
        break;
      }
      default:
        break;
    }
  }
  s.bytes = reader.size();
  s.truncated = reader.truncated();
  s.warning = reader.warning();
  return s;
}

std::string to_text(const Summary& s) {
  std::string out;
  auto line = [&](const std::string& l) { out += l + "\n"; };
  const auto& h = s.header;
  line(s.path + ": uavloc recording, format " + std::to_string(h.format_version()) +
       ", written by uavloc " + h.uavloc_version() + " on " + h.hostname() + ", DDS domain " +
       std::to_string(h.dds_domain()));
  line("  started    " + utc(h.start_ns()) + " (" + h.config_origin() + ")");
  char buf[160];
  std::snprintf(buf, sizeof buf, "  duration   %.1f s of records, %llu records, %llu bytes%s",
                s.duration_s(), static_cast<unsigned long long>(s.records),
                static_cast<unsigned long long>(s.bytes), s.truncated ? " (CUT SHORT)" : "");
  line(buf);
  line("  topics");
  for (const auto& [t, n] : s.records_per_topic) {
    std::snprintf(buf, sizeof buf, "    %-18s %10llu", t.c_str(),
                  static_cast<unsigned long long>(n));
    line(buf);
  }
  line("  drones     " + std::to_string(s.drones.size()));
  for (const auto& [d, ds] : s.drones) {
    const uint64_t gaps = ds.poses.gaps() + ds.ranges.gaps() + ds.truth.gaps();
    line("    " + d + ": " + std::to_string(ds.poses.records) + " poses, " +
         std::to_string(ds.ranges.records) + " ranges, " + std::to_string(ds.truth.records) +
         " truth; " +
         (gaps ? std::to_string(ds.poses.gaps()) + " / " + std::to_string(ds.ranges.gaps()) +
                     " / " + std::to_string(ds.truth.gaps()) + " missing by seq"
               : std::string("no seq gaps")));
  }
  std::string gds;
  for (const auto& g : s.gds) {
    const auto it = s.ranges_per_gd.find(g);
    gds += (gds.empty() ? "" : ", ") + g + " (" +
           std::to_string(it == s.ranges_per_gd.end() ? 0 : it->second) + ")";
  }
  line("  GDs        " + std::to_string(s.gds.size()) +
       (gds.empty() ? "" : ": " + gds + " ranges"));
  std::string phases;
  for (const auto& p : s.mission_phases) phases += (phases.empty() ? "" : " -> ") + p;
  line("  mission    " +
       (s.mission_id.empty() ? std::string("(no MissionState)") : s.mission_id + ": " + phases));
  line("  services   " + std::to_string(s.services.size()));
  for (const auto& [id, sv] : s.services)
    line("    " + id + " (" + sv.kind + ", last " + sv.state + ")");
  if (s.truncated) line("  warning    " + s.warning);
  return out;
}

std::string to_json(const Summary& s) {
  const auto& h = s.header;
  auto count = [](const std::string&, uint64_t v) { return std::to_string(v); };
  std::map<std::string, uint64_t> gds;
  for (const auto& g : s.gds) gds[g] = s.ranges_per_gd.count(g) ? s.ranges_per_gd.at(g) : 0;
  std::string phases = "[";
  for (size_t i = 0; i < s.mission_phases.size(); ++i)
    phases += (i ? ", " : "") + quote(s.mission_phases[i]);
  phases += "]";
  std::string out = "{";
  out += "\"path\": " + quote(s.path);
  out += ", \"format_version\": " + std::to_string(h.format_version());
  out += ", \"uavloc_version\": " + quote(h.uavloc_version());
  out += ", \"hostname\": " + quote(h.hostname());
  out += ", \"dds_domain\": " + std::to_string(h.dds_domain());
  out += ", \"start_ns\": " + std::to_string(h.start_ns());
  out += ", \"bytes\": " + std::to_string(s.bytes);
  out += ", \"records\": " + std::to_string(s.records);
  out += ", \"duration_s\": " + number(s.duration_s());
  out += ", \"first_receive_ns\": " + std::to_string(s.first_receive_ns);
  out += ", \"last_receive_ns\": " + std::to_string(s.last_receive_ns);
  out += ", \"truncated\": " + std::string(s.truncated ? "true" : "false");
  out += ", \"warning\": " + quote(s.warning);
  out += ", \"topics\": " + object(s.records_per_topic, count);
  out += ", \"drones\": " + object(s.drones, [&](const std::string&, const DroneSummary& d) {
           std::string o = "{\"poses\": " + std::to_string(d.poses.records) +
                           ", \"ranges\": " + std::to_string(d.ranges.records) +
                           ", \"truth\": " + std::to_string(d.truth.records);
           for (const auto& [name, r] :
                {std::pair{"pose", &d.poses}, {"range", &d.ranges}, {"truth", &d.truth}}) {
             o += std::string(", \"") + name + "_gaps\": " + std::to_string(r->gaps());
             if (r->records) {
               o += std::string(", \"first_") + name + "_seq\": " + std::to_string(r->first);
               o += std::string(", \"last_") + name + "_seq\": " + std::to_string(r->last);
             }
           }
           return o + "}";
         });
  out += ", \"gds\": " + object(gds, count);
  out += ", \"mission\": {\"id\": " + quote(s.mission_id) + ", \"phases\": " + phases + "}";
  out += ", \"services\": " + object(s.services, [&](const std::string&, const ServiceSummary& sv) {
           return "{\"kind\": " + quote(sv.kind) + ", \"state\": " + quote(sv.state) +
                  ", \"counters\": " + object(sv.counters, count) + "}";
         });
  return out + "}\n";
}

}  // namespace uavloc::recording
