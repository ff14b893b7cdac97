uavloc_unit_test(NAME test_runtime SOURCES test_config.cpp test_dds.cpp LIBS uavloc_runtime)
target_compile_definitions(test_runtime PRIVATE
  UAVLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Flags (issue 15): NaN, infinities and negatives where they make no sense are refused, naming the
# flag (CLI11's own number checks let NaN through).
add_test(NAME flags_refuse_nan_altitude COMMAND uavloc-survey --altitude nan)
set_tests_properties(flags_refuse_nan_altitude PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "--altitude: 'nan' is not a finite number")
add_test(NAME flags_refuse_negative_seed COMMAND uavloc-field-sim --seed -1 --static-experiment)
set_tests_properties(flags_refuse_negative_seed PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "--seed: -1 is not in")
add_test(NAME flags_refuse_infinite_time_scale COMMAND uavloc-localizer --time-scale inf)
set_tests_properties(flags_refuse_infinite_time_scale PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "--time-scale: 'inf' is not a finite number")
add_test(NAME flags_refuse_nan_settle COMMAND uavloc-dashboard --once --settle nan)
set_tests_properties(flags_refuse_nan_settle PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "--settle: 'nan' is not a finite number")
