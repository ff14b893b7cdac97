# localizer_service: association + localization algorithms -> PositionEstimate.
# uavloc_localization is the pure logic (no DDS; unit tested directly); uavloc-localizer is the
# thin DDS shell around it.
add_library(uavloc_localization STATIC
  src/associator.cpp
  src/algorithm.cpp
  src/localizer.cpp
  src/lsq.cpp
  src/paper.cpp
  src/robust.cpp
  src/drift.cpp
  src/error_model.cpp
  src/time_offset.cpp
  src/shard.cpp)
# The runtime's include directory is used for uavloc/runtime/clock.hpp only (header-only): linking
# uavloc_runtime would pull DDS into a library that must not depend on it.
target_include_directories(uavloc_localization
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/services/include)
target_link_libraries(uavloc_localization PUBLIC Eigen3::Eigen)

# The config -> parameters mapping, shared with the offline accuracy study (tests/bench).
add_library(uavloc_localizer_config STATIC src/params.cpp)
target_link_libraries(uavloc_localizer_config PUBLIC uavloc_localization uavloc_runtime)

add_executable(uavloc-localizer main.cpp)
target_link_libraries(uavloc-localizer PRIVATE uavloc_localizer_config)
set_target_properties(uavloc-localizer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
install(TARGETS uavloc-localizer RUNTIME DESTINATION bin)
