# Tests of the `gimbal` tool: tests/cli/test_cli.py (Python 3, stdlib only) runs the built binary.
# One ctest entry per TestCase class, named cli.<Class>.
if(NOT TARGET gimbal_cli)
  message(STATUS "gimbal CLI tests skipped: the tool is not built (GIMBAL_BUILD_TOOLS=OFF)")
  return()
endif()
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  message(WARNING "gimbal CLI tests skipped: no Python 3 interpreter found")
  return()
endif()

foreach(group Output Numbers NonFinite InputFormat Errors AtomicOutput Info Help)
  add_test(NAME cli.${group}
           COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.py
                   --gimbal $<TARGET_FILE:gimbal_cli> --version ${PROJECT_VERSION} ${group})
  set_tests_properties(cli.${group} PROPERTIES LABELS cli TIMEOUT 300)
endforeach()
