#pragma once
// What a recording holds, without DDS (uavloc-replay --info): duration, records per topic, the
// drones and GDs heard, the mission's phases and every service's last ServiceHealth counters.
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "uavloc/recording/format.hpp"

namespace uavloc::recording {

struct ServiceSummary {
  std::string kind;
  std::string state;  // of its last ServiceHealth: starting, running, degraded, stopping
  std::map<std::string, uint64_t> counters;  // of its last ServiceHealth
};

// The seq fields of one drone's stream (DronePose, RangeSample, DroneTruth): each writer numbers
// every sample it publishes, so a gap is a sample the recorder did not get.
struct SeqRange {
  uint64_t records = 0;
  uint32_t first = 0;  // lowest and highest seq seen
  uint32_t last = 0;
  void add(uint32_t seq);
  // Samples missing between first and last (0 when none; duplicates count against gaps).
  uint64_t gaps() const;
};

struct DroneSummary {
  SeqRange poses;   // DronePose
  SeqRange ranges;  // RangeSample
  SeqRange truth;   // DroneTruth
};

struct Summary {
  std::string path;
  Header header;
  uint64_t bytes = 0;
  uint64_t records = 0;
  int64_t first_receive_ns = 0;  // 0 when there are no records
  int64_t last_receive_ns = 0;
  std::map<std::string, uint64_t> records_per_topic;  // every topic, 0 when absent
  std::map<std::string, DroneSummary> drones;         // by drone_id
  std::map<std::string, uint64_t> ranges_per_gd;      // RangeSample records by gd_id
  std::set<std::string> gds;                          // from GroundTruth and RangeSample
  std::vector<std::string> mission_phases;  // MissionState phase changes, in order ("flying", ...)
  std::string mission_id;
  std::map<std::string, ServiceSummary> services;  // by service_id
  bool truncated = false;
  std::string warning;

  double duration_s() const {
    return static_cast<double>(last_receive_ns - first_receive_ns) * 1e-9;
  }
};

// Reads every record of `reader` (throws FormatError as Reader::next does).
Summary summarize(Reader& reader);

// Human-readable, several lines.
std::string to_text(const Summary& s);
// One JSON object (fields are only ever added): path, format_version, uavloc_version, hostname,
// start_ns, bytes, records, duration_s, first_receive_ns, last_receive_ns, truncated, warning,
// topics {name: count}, drones {id: {poses, ranges, truth,
// pose_gaps, range_gaps, truth_gaps, first_*_seq, last_*_seq}}, gds {id: ranges}, mission {id,
// phases}, services {id: {kind, state, counters {name: value}}}.
std::string to_json(const Summary& s);

}  // namespace uavloc::recording
