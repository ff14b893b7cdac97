# The whole pipeline as separate processes over real DDS (loopback), from the simulated hardware to
# the dashboard's report. Serial: it paces a mission in (accelerated) real time.
add_test(NAME pipeline_paper_testbed
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_pipeline.py
          --pipeline ${PROJECT_SOURCE_DIR}/deploy/pipeline.sh --bin ${CMAKE_BINARY_DIR}/bin
          --domain 7 --port 14617 --seed 7)
set_tests_properties(pipeline_paper_testbed PROPERTIES
  LABELS multiprocess RUN_SERIAL TRUE TIMEOUT 400
  ENVIRONMENT "${UAVLOC_TEST_ENV}")

# uavloc-localizer restart (SIGKILL mid-mission) and two-shard scale-out against a synthetic flight
# published by the test (issue 6; DDS domains 85-88).
add_executable(test_localizer_scaleout test_localizer_scaleout.cpp)
target_link_libraries(test_localizer_scaleout PRIVATE uavloc_localization uavloc_runtime GTest::gtest
  GTest::gtest_main)
add_dependencies(test_localizer_scaleout uavloc-localizer)
target_compile_definitions(test_localizer_scaleout PRIVATE
  UAVLOC_LOCALIZER_EXE="$<TARGET_FILE:uavloc-localizer>")
add_test(NAME localizer_restart_and_shards COMMAND test_localizer_scaleout)
set_tests_properties(localizer_restart_and_shards PROPERTIES
  LABELS multiprocess TIMEOUT 300 ENVIRONMENT "${UAVLOC_TEST_ENV}")

# The dashboard's full-screen live view in a tmux pane against the real pipeline (issue 7): all GDs
# shown, progress advancing, a killed service shown DEAD, q quitting cleanly. Domain and port from
# the dashboard's own ranges (90-99, 15100-15199).
add_test(NAME dashboard_live_tmux
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_dashboard_live.py
          --pipeline ${PROJECT_SOURCE_DIR}/deploy/pipeline.sh --bin ${CMAKE_BINARY_DIR}/bin
          --config ${PROJECT_SOURCE_DIR}/deploy/config/paper-testbed.pbtxt
          --domain 91 --port 15110 --seed 3 --speed 2)
set_tests_properties(dashboard_live_tmux PROPERTIES
  LABELS multiprocess RUN_SERIAL TRUE TIMEOUT 400
  ENVIRONMENT "${UAVLOC_TEST_ENV}")

# Recorder and replay (issue 8): a recorded mission's record counts equal what the services
# published, and replaying it (--fast) into a fresh localizer gives the live run's final estimates.
# DDS domains 60-61, UDP port 14660.
add_test(NAME record_replay
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_record_replay.py
          --pipeline ${PROJECT_SOURCE_DIR}/deploy/pipeline.sh --bin ${CMAKE_BINARY_DIR}/bin
          --domain 60 --port 14660 --seed 11)
set_tests_properties(record_replay PROPERTIES
  LABELS multiprocess RUN_SERIAL TRUE TIMEOUT 500
  ENVIRONMENT "${UAVLOC_TEST_ENV}")
