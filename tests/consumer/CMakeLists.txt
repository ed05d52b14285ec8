# Builds a small project against the *installed* gimbal package, as {fmt}'s test/find-package-test
# does: install this build tree into a scratch prefix, configure and build tests/consumer/project
# there with find_package(gimbal CONFIG REQUIRED), run it and check what it prints
# (run_consumer.cmake does the steps, so that ctest runs them as one test after the build).
add_test(NAME consumer_find_package
         COMMAND ${CMAKE_COMMAND}
                 "-DGIMBAL_BUILD_DIR=${PROJECT_BINARY_DIR}"
                 "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work"
                 "-DPROJECT_DIR=${CMAKE_CURRENT_SOURCE_DIR}/project"
                 "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}"
                 "-DGENERATOR=${CMAKE_GENERATOR}"
                 "-DBUILD_TYPE=$<CONFIG>"
                 "-DEXPECTED_VERSION=${PROJECT_VERSION}"
                 "-DREADME=${PROJECT_SOURCE_DIR}/README.md"
                 # A sanitizer build's static library needs the same runtime in the consumer, and
                 # the TSan build's TBB.
                 "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
                 "-DLINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
                 "-DEXTRA_PREFIX_PATH=${CMAKE_PREFIX_PATH}"
                 "-DBUILD_RPATH=${CMAKE_BUILD_RPATH}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(consumer_find_package PROPERTIES TIMEOUT 600)
