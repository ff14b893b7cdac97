# Container tests (label `containers`): deploy/compose/sim.yml on the project's own networks, with
# faults. They need the images (`deploy/uavloc images`, which `deploy/uavloc test` runs first) and
# a Docker engine; without one they are skipped (exit 77), saying so.
foreach(scenario clean kill-localizer radio-outage pause-gateway late-dashboard)
  add_test(NAME containers_${scenario}
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_compose.py
            --compose ${PROJECT_SOURCE_DIR}/deploy/compose/sim.yml --scenario ${scenario})
  set_tests_properties(containers_${scenario} PROPERTIES
    LABELS containers RUN_SERIAL TRUE TIMEOUT 600 SKIP_RETURN_CODE 77)
endforeach()

# drone.yml and station.yml (the real field station) load in this docker-compose, with and without
# a site config; a missing mandatory variable is refused with its message.
add_test(NAME containers_field_compose_files
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_field_compose.sh ${PROJECT_SOURCE_DIR}/deploy/compose)
set_tests_properties(containers_field_compose_files PROPERTIES
  LABELS containers SKIP_RETURN_CODE 77 TIMEOUT 60)
