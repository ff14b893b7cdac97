# dashboard_cli: the mission monitor. uavloc_dashboard is the DDS-free model and views (snapshot
# types, statistics, progress along the planned path, JSON report, table, CSV, SVG, the live
# full-screen frame); uavloc-dashboard is the thin DDS and terminal shell around it.
add_library(uavloc_dashboard STATIC
  snapshot.cpp
  summary.cpp
  json.cpp
  table.cpp
  model.cpp
  progress.cpp
  csv.cpp
  svg.cpp
  live.cpp)
target_include_directories(uavloc_dashboard PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# MissionPath (pure geometry) is the simulator's own path, so progress matches what is flown.
target_link_libraries(uavloc_dashboard PUBLIC uavloc_field_sim)

add_executable(uavloc-dashboard main.cpp terminal.cpp)
target_link_libraries(uavloc-dashboard PRIVATE uavloc_dashboard uavloc_runtime)
set_target_properties(uavloc-dashboard PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
