# dashboard_cli: the mission monitor. uavloc_dashboard is the DDS-free model and views (snapshot
# types, statistics, JSON report, table); uavloc-dashboard is the thin DDS shell around it.
add_library(uavloc_dashboard STATIC
  snapshot.cpp
  summary.cpp
  json.cpp
  table.cpp
  model.cpp)
target_include_directories(uavloc_dashboard PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)

add_executable(uavloc-dashboard main.cpp)
target_link_libraries(uavloc-dashboard PRIVATE uavloc_dashboard uavloc_runtime)
set_target_properties(uavloc-dashboard PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
