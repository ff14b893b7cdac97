# Issue 14: the bus attacks tried by an intruder participant during real missions, unsecured (the
# run-id and writer checks inside uavloc) and under DDS Security (keys made by uavloc-certs).
# DDS domains 70-71, UDP ports 14670-14671.
add_executable(uavloc-intruder intruder.cpp)
target_link_libraries(uavloc-intruder PRIVATE uavloc_runtime)

add_test(NAME security_attacks_unsecured
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_attacks.py --mode unsecured
          --pipeline ${PROJECT_SOURCE_DIR}/deploy/pipeline.sh --bin ${CMAKE_BINARY_DIR}/bin
          --intruder $<TARGET_FILE:uavloc-intruder> --domain 70 --port 14670 --seed 5)
add_test(NAME security_attacks_secured
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_attacks.py --mode secured
          --pipeline ${PROJECT_SOURCE_DIR}/deploy/pipeline.sh --bin ${CMAKE_BINARY_DIR}/bin
          --certs ${PROJECT_SOURCE_DIR}/deploy/security/uavloc-certs
          --intruder $<TARGET_FILE:uavloc-intruder> --domain 71 --port 14671 --seed 5)
set_tests_properties(security_attacks_unsecured security_attacks_secured PROPERTIES
  LABELS "multiprocess;security" RUN_SERIAL TRUE TIMEOUT 600
  ENVIRONMENT "${UAVLOC_TEST_ENV}")

# The access table and the identity encoding (pure logic).
uavloc_unit_test(NAME test_access SOURCES test_access.cpp LIBS uavloc_runtime)

# A leaked key revoked by re-issuing the permissions without it (domain 72).
add_test(NAME security_revoke
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_revoke.py
          --certs ${PROJECT_SOURCE_DIR}/deploy/security/uavloc-certs --bin ${CMAKE_BINARY_DIR}/bin
          --intruder $<TARGET_FILE:uavloc-intruder> --domain 72)
set_tests_properties(security_revoke PROPERTIES LABELS security TIMEOUT 200 ENVIRONMENT "${UAVLOC_TEST_ENV}")
