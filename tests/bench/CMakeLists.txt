# Benchmarks: print figures, assert nothing; not registered with ctest.
add_executable(bench_localization bench_localization.cpp)
target_link_libraries(bench_localization PRIVATE uavloc_localization)
target_include_directories(bench_localization PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/localization)
