// dds::status_totals: DDS's own statuses summed over a participant's readers and writers.
#include <array>
#include <vector>

#include "uavloc/runtime/dds.hpp"

namespace uavloc::dds {
namespace {

std::vector<dds_entity_t> children(dds_entity_t e) {
  std::vector<dds_entity_t> out(16);
  for (;;) {
    const dds_return_t n = dds_get_children(e, out.data(), out.size());
    if (n < 0) return {};
    if (static_cast<size_t>(n) <= out.size()) {
      out.resize(static_cast<size_t>(n));
      return out;
    }
    out.resize(static_cast<size_t>(n));
  }
}

std::string topic_of(dds_entity_t reader_or_writer) {
  std::array<char, 128> name{};
  const dds_entity_t t = dds_get_topic(reader_or_writer);
  if (t < 0 || dds_get_name(t, name.data(), name.size()) < 0) return "?";
  return name.data();
}

}  // namespace

StatusTotals status_totals(dds_entity_t participant) {
  StatusTotals out;
  for (const dds_entity_t parent : children(participant)) {
    for (const dds_entity_t e : children(parent)) {
      // Readers answer the reader statuses, writers the writer's; anything else refuses both.
      dds_sample_lost_status_t lost{};
      if (dds_get_sample_lost_status(e, &lost) == DDS_RETCODE_OK) {
        out.sample_lost += lost.total_count;
        if (lost.total_count_change > 0) out.sample_lost_topic = topic_of(e);
        dds_sample_rejected_status_t rejected{};
        if (dds_get_sample_rejected_status(e, &rejected) == DDS_RETCODE_OK) {
          out.sample_rejected += rejected.total_count;
          if (rejected.total_count_change > 0) out.sample_rejected_topic = topic_of(e);
        }
        dds_requested_incompatible_qos_status_t req{};
        if (dds_get_requested_incompatible_qos_status(e, &req) == DDS_RETCODE_OK) {
          out.incompatible_qos += req.total_count;
          if (req.total_count_change > 0) out.incompatible_qos_topic = topic_of(e);
        }
        continue;
      }
      dds_offered_incompatible_qos_status_t off{};
      if (dds_get_offered_incompatible_qos_status(e, &off) == DDS_RETCODE_OK) {
        out.incompatible_qos += off.total_count;
        if (off.total_count_change > 0) out.incompatible_qos_topic = topic_of(e);
      }
    }
  }
  return out;
}

}  // namespace uavloc::dds
