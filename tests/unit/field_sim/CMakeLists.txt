uavloc_unit_test(NAME test_field_sim SOURCES test_mission_path.cpp test_noise.cpp test_autopilot.cpp
  LIBS uavloc_field_sim)
