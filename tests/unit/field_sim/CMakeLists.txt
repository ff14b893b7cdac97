uavloc_unit_test(NAME test_field_sim
  SOURCES test_mission_path.cpp test_noise.cpp test_autopilot.cpp test_link_model.cpp test_error_sources.cpp
          test_static_experiment.cpp test_plan.cpp test_flight.cpp test_mismatch.cpp
  LIBS uavloc_field_sim uavloc_field_sim_config uavloc_planner)

# The planner's output files, parsed as JSON (Python's json) and WPL 110.
add_test(NAME plan_files_load_as_qgc_json
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_plan_json.py $<TARGET_FILE:uavloc-plan>
          ${CMAKE_CURRENT_BINARY_DIR}/plan_out)
set_tests_properties(plan_files_load_as_qgc_json PROPERTIES LABELS unit)

# The static ground-error mode end to end through the executable (no network): the table prints.
add_test(NAME field_sim_static_experiment_table
  COMMAND $<TARGET_FILE:uavloc-field-sim> --static-experiment --altitude 20 --static-d 5 20 --static-samples 200)
set_tests_properties(field_sim_static_experiment_table PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "combined +20\\.0 +20\\.0")
