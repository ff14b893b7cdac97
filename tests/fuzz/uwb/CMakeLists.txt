# libFuzzer harnesses for the UWB parsers: the TLV decoder and the shell line parsers.
# With clang they are built as fuzzers (-fsanitize=fuzzer,address,undefined; run them by hand,
# e.g. `build/tests/fuzz/uwb/fuzz_uwb_tlv tests/fuzz/uwb/corpus/tlv`). With any compiler the same
# harness is also linked with a small replay main() and run by ctest over the seed corpus, so the
# harness code and every seed (each a case that once mattered) stay exercised under gcc.
set(_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
foreach(h tlv shell)
  add_executable(fuzz_uwb_${h}_replay fuzz_${h}.cpp replay_main.cpp)
  target_link_libraries(fuzz_uwb_${h}_replay PRIVATE uavloc_uwb)
  add_test(NAME fuzz_uwb_${h}_replay COMMAND fuzz_uwb_${h}_replay ${_corpus}/${h})
  set_tests_properties(fuzz_uwb_${h}_replay PROPERTIES LABELS "unit;fuzz")
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    add_executable(fuzz_uwb_${h} fuzz_${h}.cpp)
    target_compile_options(fuzz_uwb_${h} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(fuzz_uwb_${h} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(fuzz_uwb_${h} PRIVATE uavloc_uwb)
  endif()
endforeach()
