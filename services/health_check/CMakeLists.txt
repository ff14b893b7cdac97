add_executable(uavloc-health main.cpp)
target_link_libraries(uavloc-health PRIVATE uavloc_runtime)
set_target_properties(uavloc-health PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
