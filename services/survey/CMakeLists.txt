add_executable(uavloc-survey main.cpp)
target_link_libraries(uavloc-survey PRIVATE uavloc_runtime)
set_target_properties(uavloc-survey PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
