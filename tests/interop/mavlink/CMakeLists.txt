# pymavlink (the reference MAVLink implementation) as the autopilot, against the real
# uavloc-gateway-mavlink over UDP and over a serial pty pair (socat), checked through DronePose on
# DDS. Domains 50-59 and ports 14700-14799 belong to the MAVLink tests.
add_executable(uavloc-test-pose-dump pose_dump.cpp)
target_link_libraries(uavloc-test-pose-dump PRIVATE uavloc_runtime)
set_target_properties(uavloc-test-pose-dump PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

set(_interop ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_pymavlink_autopilot.py --bin ${CMAKE_BINARY_DIR}/bin)
add_test(NAME interop_mavlink_udp COMMAND ${_interop} --link udp --domain 51 --port 14751)
add_test(NAME interop_mavlink_serial COMMAND ${_interop} --link serial --domain 52 --timesync)
set_tests_properties(interop_mavlink_udp interop_mavlink_serial PROPERTIES
  LABELS interop TIMEOUT 120 ENVIRONMENT "${UAVLOC_TEST_ENV}")
