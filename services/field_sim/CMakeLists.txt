# The simulated field: pure pieces (path, noise, link model, static experiments, MAVLink autopilot
# frames, DWM1001 shell tag) in a library, the config mapping in a second one (it needs the
# runtime's config), the pacing loop in the executable.
add_library(uavloc_field_sim STATIC
  src/a2g.cpp
  src/mission_path.cpp
  src/error_sources.cpp
  src/link_model.cpp
  src/static_experiment.cpp
  src/flight.cpp
  src/autopilot.cpp
  uwb_tag.cpp)
target_include_directories(uavloc_field_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR})
# No uavloc_localization: the simulator's physics is its own (src/a2g.cpp), never the localizer's
# model, so the localizer is tested against an independent implementation of the paper.
target_link_libraries(uavloc_field_sim PUBLIC uavloc_mavlink Eigen3::Eigen)

add_library(uavloc_field_sim_config STATIC src/sim_config.cpp)
target_link_libraries(uavloc_field_sim_config PUBLIC uavloc_field_sim uavloc_runtime)

add_executable(uavloc-field-sim main.cpp)
target_link_libraries(uavloc-field-sim PRIVATE uavloc_field_sim_config uavloc_runtime)
set_target_properties(uavloc-field-sim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
