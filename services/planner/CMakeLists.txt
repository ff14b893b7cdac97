# uavloc-plan: flight plans (QGC .plan, WPL 110) from the simulator's mission path code.
add_library(uavloc_planner STATIC src/qgc_plan.cpp)
target_include_directories(uavloc_planner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(uavloc_planner PUBLIC uavloc_field_sim)

add_executable(uavloc-plan main.cpp)
target_link_libraries(uavloc-plan PRIVATE uavloc_planner uavloc_field_sim_config uavloc_runtime)
set_target_properties(uavloc-plan PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
