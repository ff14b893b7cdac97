uavloc_unit_test(NAME test_mavlink
  SOURCES test_url.cpp test_decoder.cpp test_signing.cpp test_geodesy.cpp test_pose_tracker.cpp test_time_map.cpp
          test_transport.cpp test_ground_station.cpp
  LIBS uavloc_mavlink util)
