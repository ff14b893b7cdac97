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

# MAVLink 2 signing (UDP): a signing pymavlink autopilot with the gateway's key (poses, replays
# rejected), an unsigned one accepted and counted, a wrong key and --require-signing (no poses).
add_test(NAME interop_mavlink_signed COMMAND ${_interop} --link udp --domain 53 --port 14753 --signing signed)
add_test(NAME interop_mavlink_signing_accept_unsigned
  COMMAND ${_interop} --link udp --domain 54 --port 14754 --signing accept-unsigned)
add_test(NAME interop_mavlink_signing_wrong_key
  COMMAND ${_interop} --link udp --domain 55 --port 14755 --signing wrong-key)
add_test(NAME interop_mavlink_signing_require_unsigned
  COMMAND ${_interop} --link udp --domain 56 --port 14756 --signing require-unsigned)
set_tests_properties(interop_mavlink_signed interop_mavlink_signing_accept_unsigned interop_mavlink_signing_wrong_key
  interop_mavlink_signing_require_unsigned PROPERTIES LABELS interop TIMEOUT 120 ENVIRONMENT "${UAVLOC_TEST_ENV}")

# Garbage with start bytes between good frames (issue 15): every position still arrives.
add_test(NAME interop_mavlink_udp_garbage COMMAND ${_interop} --link udp --domain 57 --port 14757 --garbage)
add_test(NAME interop_mavlink_serial_garbage COMMAND ${_interop} --link serial --domain 58 --garbage)
set_tests_properties(interop_mavlink_udp_garbage interop_mavlink_serial_garbage PROPERTIES
  LABELS interop TIMEOUT 120 ENVIRONMENT "${UAVLOC_TEST_ENV}")

# --drone picks the config's entry (issue 13): URL, HOME source and heartbeat timeout from the
# second drone of a config with two, no link flags.
add_test(NAME interop_mavlink_drone_from_config COMMAND ${_interop} --link udp --domain 59 --port 14759 --drone-from-config)
set_tests_properties(interop_mavlink_drone_from_config PROPERTIES
  LABELS interop TIMEOUT 120 ENVIRONMENT "${UAVLOC_TEST_ENV}")
