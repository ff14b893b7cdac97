#pragma once
// The uavloc topics: name, generated type and QoS profile of each, bound together once.
#include "uavloc.h"  // idlc-generated from idl/uavloc.idl
#include "uavloc/runtime/dds.hpp"
#include "uavloc/runtime/qos.hpp"

namespace uavloc {
// ServiceHealth.counters' bound in idl/uavloc.idl: counters beyond it (in name order) are not sent.
inline constexpr size_t kMaxHealthCounters = 64;
}  // namespace uavloc

namespace uavloc::dds {

#define UAVLOC_TOPIC(TYPE, NAME, PROFILE)                                           \
  template <>                                                                       \
  struct TopicTraits<TYPE> {                                                        \
    static const dds_topic_descriptor_t* descriptor() { return &TYPE##_desc; }      \
    static const char* name() { return NAME; }                                      \
    static Qos qos() { return PROFILE(); }                                          \
  };

UAVLOC_TOPIC(uavloc_DronePose, "DronePose", qos::sensor_stream)
UAVLOC_TOPIC(uavloc_DroneTruth, "DroneTruth", qos::sensor_stream)
UAVLOC_TOPIC(uavloc_RangeSample, "RangeSample", qos::sensor_stream)
UAVLOC_TOPIC(uavloc_GroundTruth, "GroundTruth", qos::state)
UAVLOC_TOPIC(uavloc_MissionState, "MissionState", qos::state)
UAVLOC_TOPIC(uavloc_PositionEstimate, "PositionEstimate", qos::state)
UAVLOC_TOPIC(uavloc_ServiceHealth, "ServiceHealth", qos::health)

#undef UAVLOC_TOPIC

// Creates the topic with its profile.
template <class T>
Topic<T> make_topic(const Participant& p) {
  return Topic<T>(p, TopicTraits<T>::qos());
}

// A topic together with its writer (the common case for publishing services).
template <class T>
struct Publication {
  explicit Publication(const Participant& p) : topic(make_topic<T>(p)), writer(p, topic) {}
  Topic<T> topic;
  Writer<T> writer;
};

// A topic together with its reader.
template <class T>
struct Subscription {
  explicit Subscription(const Participant& p) : topic(make_topic<T>(p)), reader(p, topic) {}
  Topic<T> topic;
  Reader<T> reader;
};

}  // namespace uavloc::dds
