# The benchmark report's writer and comparison (tools/report/) on a recorded run
# (tests/report/test_report.py, data/bench_small.json). The plots need Debian's python3-matplotlib,
# run with /usr/bin/python3 as tools/bench-report does; without it these tests are skipped with
# one line. One ctest entry per TestCase class, named report.<Class> (every class of the file).
# They run no compiled code, so the sanitizer builds leave them to the plain stage.
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  return()
endif()
set(GIMBAL_REPORT_PYTHON /usr/bin/python3)
if(NOT EXISTS ${GIMBAL_REPORT_PYTHON})
  message(STATUS "gimbal: report tests skipped, missing: /usr/bin/python3 (python3)")
  return()
endif()
execute_process(COMMAND ${GIMBAL_REPORT_PYTHON} -c "import matplotlib" RESULT_VARIABLE GIMBAL_NO_MATPLOTLIB
                OUTPUT_QUIET ERROR_QUIET)
if(GIMBAL_NO_MATPLOTLIB)
  message(STATUS "gimbal: report tests skipped, missing: python3-matplotlib")
  return()
endif()

foreach(group Report Goals Plan Compare)
  add_test(NAME report.${group} COMMAND ${GIMBAL_REPORT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_report.py ${group})
  set_tests_properties(report.${group} PROPERTIES LABELS report TIMEOUT 300
                       ENVIRONMENT "MPLCONFIGDIR=${CMAKE_CURRENT_BINARY_DIR}/mplconfig")
endforeach()
