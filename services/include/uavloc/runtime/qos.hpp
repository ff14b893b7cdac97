#pragma once
// The QoS profiles of every uavloc topic, in one place (DESIGN.md "Topics"). Profiles are set on
// the topic; readers and writers inherit them.
#include <chrono>

#include "uavloc/runtime/dds.hpp"

namespace uavloc::qos {

// History depth of the sensor streams: a whole mission per instance (10 Hz for > 2.5 h).
inline constexpr int32_t kStreamDepth = 100000;

// DronePose, RangeSample: reliable, transient-local, deep keep-last.
// Why the durability service: in Cyclone 0.10 what a late-joining reader receives from a
// transient-local writer is bounded by the durability-service history (default keep-last 1 per
// instance), not by the writer's history QoS. Measured on Debian's 0.10.2: a late reader got 10 of
// 50,000 samples without it and all 50,000 with it. Readers inherit the deep keep-last history,
// which is what lets them hold the backlog.
inline dds::Qos sensor_stream() {
  dds::Qos q;
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_durability(q.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, kStreamDepth);
  dds_qset_durability_service(q.get(), 0, DDS_HISTORY_KEEP_LAST, kStreamDepth, DDS_LENGTH_UNLIMITED,
                              DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  dds_qset_resource_limits(q.get(), DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  return q;
}

// GroundTruth, MissionState, PositionEstimate: the latest value per instance, also for late joiners.
inline dds::Qos state() {
  dds::Qos q;
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_durability(q.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 1);
  return q;
}

// ServiceHealth liveliness lease: a service that stops asserting liveliness (crash, SIGKILL, pause)
// is NOT_ALIVE to readers after this long.
inline constexpr std::chrono::milliseconds kHealthLease{3000};

// ServiceHealth: reliable, keep-last 1, automatic liveliness with a lease. Transient-local so a
// dashboard that joins late sees every live service's latest counters at once (a dead writer's
// sample is not kept: there is no durability service for it).
inline dds::Qos health() {
  dds::Qos q;
  dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_liveliness(q.get(), DDS_LIVELINESS_AUTOMATIC, dds::to_dds(kHealthLease));
  return q;
}

}  // namespace uavloc::qos
