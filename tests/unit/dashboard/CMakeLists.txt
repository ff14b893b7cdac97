# Unit tests of dashboard_cli's library (uavloc_dashboard, no DDS).
#
# Golden files (golden/report.json, table.txt, export.csv, map.svg, live_*.txt) hold the exact
# output for the fixed snapshot in fixture.hpp. After an intended change of the report or the table, regenerate them with
#   UAVLOC_UPDATE_GOLDEN=1 ctest --test-dir <build> -R 'Golden'
# (or run test_dashboard with that variable set), then review the diff before committing.
uavloc_unit_test(NAME test_dashboard
  SOURCES test_snapshot.cpp test_summary.cpp test_json.cpp test_table.cpp test_model.cpp
          test_progress.cpp test_csv.cpp test_svg.cpp test_live.cpp
  LIBS uavloc_dashboard)
target_compile_definitions(test_dashboard PRIVATE
  UAVLOC_DASHBOARD_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")

# The committed golden report is valid JSON (python's strict parser, NaN/Infinity rejected) and
# follows the public schema; check_report.py works on any report file.
add_test(NAME dashboard_golden_report_schema
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_report.py
          ${CMAKE_CURRENT_SOURCE_DIR}/golden/report.json)
set_tests_properties(dashboard_golden_report_schema PROPERTIES LABELS unit)

# The golden map picture is well-formed XML (python's xml.etree), an SVG with the documented parts.
add_test(NAME dashboard_golden_svg_xml
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_svg.py
          ${CMAKE_CURRENT_SOURCE_DIR}/golden/map.svg --gds 4 --algorithms 2 --ellipses 1)
set_tests_properties(dashboard_golden_svg_xml PROPERTIES LABELS unit)
