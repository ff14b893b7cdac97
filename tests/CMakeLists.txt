# Tests at three levels (STYLE 14): unit (gtest, per module), integration (both ends of a wire
# protocol), multi-process (the pipeline over real DDS on loopback). Every test that touches DDS runs
# with CYCLONEDDS_URI = deploy/dds/loopback.xml and its own DDS domain.
include(GoogleTest)

set(UAVLOC_LOOPBACK_XML ${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml)
set(UAVLOC_TEST_ENV "CYCLONEDDS_URI=file://${UAVLOC_LOOPBACK_XML}")

# uavloc_unit_test(NAME name SOURCES ... LIBS ...): one gtest executable, its tests registered.
function(uavloc_unit_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  gtest_discover_tests(${T_NAME}
    PROPERTIES LABELS unit ENVIRONMENT "${UAVLOC_TEST_ENV}"
    DISCOVERY_TIMEOUT 30)
endfunction()

foreach(module runtime uwb mavlink localization field_sim dashboard recording)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${module}/CMakeLists.txt)
    add_subdirectory(unit/${module})
  endif()
endforeach()

# Fuzz harnesses (libFuzzer, built only when the C++ compiler is clang): tests/fuzz/<module>/.
file(GLOB _fuzz_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/*)
foreach(dir ${_fuzz_dirs})
  if(EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/interop/CMakeLists.txt)
  add_subdirectory(interop)
endif()

# Benchmarks (print figures, not tests).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/multiprocess/CMakeLists.txt)
  add_subdirectory(multiprocess)
endif()

add_subdirectory(security)
add_subdirectory(containers)
