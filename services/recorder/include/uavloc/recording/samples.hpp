#pragma once
// The DDS side of the recording format: IDL C structs (idl/uavloc.idl) <-> their protobuf mirrors
// (idl/recording.proto), and Mirror<T>, which ties each struct to its Record field so recorder and
// replay handle every topic with one template. Conversions are exact (every field, bit for bit;
// strings longer than the IDL bound are truncated on the way back, as DDS would).
#include <vector>

#include "recording.pb.h"
#include "uavloc.h"  // idlc-generated

namespace uavloc::recording {

void to_proto(const uavloc_DronePose& in, DronePose& out);
void to_proto(const uavloc_RangeSample& in, RangeSample& out);
void to_proto(const uavloc_GroundTruth& in, GroundTruth& out);
void to_proto(const uavloc_DroneTruth& in, DroneTruth& out);
void to_proto(const uavloc_MissionState& in, MissionState& out);
void to_proto(const uavloc_PositionEstimate& in, PositionEstimate& out);
void to_proto(const uavloc_ServiceHealth& in, ServiceHealth& out);

// `out` is zeroed first. ServiceHealth's counters point into `storage` (at most the IDL's 32).
void from_proto(const DronePose& in, uavloc_DronePose& out);
void from_proto(const RangeSample& in, uavloc_RangeSample& out);
void from_proto(const GroundTruth& in, uavloc_GroundTruth& out);
void from_proto(const DroneTruth& in, uavloc_DroneTruth& out);
void from_proto(const MissionState& in, uavloc_MissionState& out);
void from_proto(const PositionEstimate& in, uavloc_PositionEstimate& out);
void from_proto(const ServiceHealth& in, uavloc_ServiceHealth& out,
                std::vector<uavloc_Counter>& storage);

template <class T>
struct Mirror;

#define UAVLOC_MIRROR(TYPE, FIELD, CASE)                                 \
  template <>                                                            \
  struct Mirror<uavloc_##TYPE> {                                         \
    using Proto = TYPE;                                                  \
    static constexpr Record::SampleCase kCase = Record::CASE;            \
    static const Proto& get(const Record& r) { return r.FIELD(); }       \
    static Proto* mutable_get(Record& r) { return r.mutable_##FIELD(); } \
  };

UAVLOC_MIRROR(DronePose, drone_pose, kDronePose)
UAVLOC_MIRROR(RangeSample, range_sample, kRangeSample)
UAVLOC_MIRROR(GroundTruth, ground_truth, kGroundTruth)
UAVLOC_MIRROR(DroneTruth, drone_truth, kDroneTruth)
UAVLOC_MIRROR(MissionState, mission_state, kMissionState)
UAVLOC_MIRROR(PositionEstimate, position_estimate, kPositionEstimate)
UAVLOC_MIRROR(ServiceHealth, service_health, kServiceHealth)

#undef UAVLOC_MIRROR

// Calls fn(tag) with a default-constructed T* tag for every topic type (for per-topic setup).
template <class Fn>
void for_each_topic_type(Fn&& fn) {
  fn(static_cast<uavloc_DronePose*>(nullptr));
  fn(static_cast<uavloc_RangeSample*>(nullptr));
  fn(static_cast<uavloc_GroundTruth*>(nullptr));
  fn(static_cast<uavloc_DroneTruth*>(nullptr));
  fn(static_cast<uavloc_MissionState*>(nullptr));
  fn(static_cast<uavloc_PositionEstimate*>(nullptr));
  fn(static_cast<uavloc_ServiceHealth*>(nullptr));
}

}  // namespace uavloc::recording
