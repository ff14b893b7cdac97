# libFuzzer harness for the recording reader. With clang a fuzzer (-fsanitize=fuzzer,address,
# undefined; by hand: `build/tests/fuzz/recording/fuzz_recording_reader tests/fuzz/recording/corpus`);
# with any compiler the same harness under the UWB fuzzers' replay main(), run by ctest over the
# seed corpus (small v2 and v1 recordings written by the Writer) and its mutations.
set(_replay_main ${CMAKE_CURRENT_SOURCE_DIR}/../uwb/replay_main.cpp)
add_executable(fuzz_recording_reader_replay fuzz_reader.cpp ${_replay_main})
target_link_libraries(fuzz_recording_reader_replay PRIVATE uavloc_recording)
add_test(NAME fuzz_recording_reader_replay COMMAND fuzz_recording_reader_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set_tests_properties(fuzz_recording_reader_replay PROPERTIES LABELS "unit;fuzz" TIMEOUT 120)
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(fuzz_recording_reader fuzz_reader.cpp)
  target_compile_options(fuzz_recording_reader PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_recording_reader PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_recording_reader PRIVATE uavloc_recording)
endif()
