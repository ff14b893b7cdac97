# The whole pipeline as separate processes over real DDS (loopback), from the simulated hardware to
# the dashboard's report. Serial: it paces a mission in (accelerated) real time.
add_test(NAME pipeline_paper_testbed
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_pipeline.py
          --pipeline ${PROJECT_SOURCE_DIR}/deploy/pipeline.sh --bin ${CMAKE_BINARY_DIR}/bin
          --domain 7 --port 14617 --seed 7)
set_tests_properties(pipeline_paper_testbed PROPERTIES
  LABELS multiprocess RUN_SERIAL TRUE TIMEOUT 400
  ENVIRONMENT "${UAVLOC_TEST_ENV}")
