# Unit tests of uavloc_localization (no DDS).
uavloc_unit_test(NAME test_localization
  SOURCES test_associator.cpp test_lsq.cpp test_localizer.cpp test_algorithms.cpp test_drift.cpp
  LIBS uavloc_localization)

# uavloc-localizer as a process over DDS on loopback (domain 20 + pid % 10).
uavloc_unit_test(NAME test_localizer_service
  SOURCES test_localizer_service.cpp
  LIBS uavloc_localization uavloc_runtime)
add_dependencies(test_localizer_service uavloc-localizer)
target_compile_definitions(test_localizer_service PRIVATE
  UAVLOC_LOCALIZER_EXE="$<TARGET_FILE:uavloc-localizer>")
