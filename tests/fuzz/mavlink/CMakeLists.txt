# The MAVLink decoder's fuzz harness. With clang: a libFuzzer binary (run it by hand:
#   build/tests/fuzz/mavlink/fuzz_mavlink_decoder tests/fuzz/mavlink/corpus -max_total_time=60).
# Always: the same harness under a replay driver over the seed corpus (real frames made by
# pymavlink, with noise) plus mutations and random data, registered as a ctest.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(fuzz_mavlink_decoder fuzz_decoder.cpp)
  target_compile_options(fuzz_mavlink_decoder PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_mavlink_decoder PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_mavlink_decoder PRIVATE uavloc_mavlink)
endif()

add_executable(fuzz_mavlink_decoder_replay fuzz_decoder.cpp replay_main.cpp)
target_link_libraries(fuzz_mavlink_decoder_replay PRIVATE uavloc_mavlink)
add_test(NAME fuzz_mavlink_decoder_replay
  COMMAND fuzz_mavlink_decoder_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set_tests_properties(fuzz_mavlink_decoder_replay PROPERTIES LABELS fuzz TIMEOUT 120)
