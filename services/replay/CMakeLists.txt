add_executable(uavloc-replay main.cpp)
target_link_libraries(uavloc-replay PRIVATE uavloc_recording_samples uavloc_runtime)
set_target_properties(uavloc-replay PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
