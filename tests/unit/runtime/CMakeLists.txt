uavloc_unit_test(NAME test_runtime SOURCES test_config.cpp test_dds.cpp LIBS uavloc_runtime)
target_compile_definitions(test_runtime PRIVATE
  UAVLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
