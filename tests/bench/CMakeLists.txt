# Benchmarks: print figures, assert nothing; not registered with ctest.
add_executable(bench_localization bench_localization.cpp)
target_link_libraries(bench_localization PRIVATE uavloc_localization)
target_include_directories(bench_localization PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/localization)

# The accuracy of every algorithm over many simulated missions, in-process (the simulator's Flight
# fed to the localizer core): `study_accuracy --help`. Prints figures for the README.
add_executable(study_accuracy study_accuracy.cpp)
target_link_libraries(study_accuracy PRIVATE uavloc_localizer_config uavloc_field_sim_config)
target_compile_definitions(study_accuracy PRIVATE
  UAVLOC_DEFAULT_CONFIG="${PROJECT_SOURCE_DIR}/deploy/config/paper-testbed.pbtxt")
