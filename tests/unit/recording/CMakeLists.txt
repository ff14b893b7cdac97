# Unit tests of the recording format (services/recorder: uavloc_recording, no DDS) and of the IDL <->
# protobuf conversions (uavloc_recording_samples).
uavloc_unit_test(NAME test_recording
  SOURCES test_format.cpp test_samples.cpp
  LIBS uavloc_recording_samples)
