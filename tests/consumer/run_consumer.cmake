# Script for the consumer_find_package test (see CMakeLists.txt next to it).
# Inputs: GIMBAL_BUILD_DIR WORK_DIR PROJECT_DIR CXX_COMPILER GENERATOR BUILD_TYPE EXPECTED_VERSION.
cmake_minimum_required(VERSION 3.21)

function(run step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "consumer test, ${step} failed (${rc}):\n${ARGN}\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

if(NOT BUILD_TYPE)
  set(BUILD_TYPE Release)
endif()
set(prefix ${WORK_DIR}/prefix)
file(REMOVE_RECURSE ${WORK_DIR})

# 1. Install the already-built gimbal.
run(install ${CMAKE_COMMAND} --install ${GIMBAL_BUILD_DIR} --prefix ${prefix} --config ${BUILD_TYPE})

# The installed public headers must not need xsimd (no SIMD types in the public surface).
file(GLOB_RECURSE headers ${prefix}/include/gimbal/*.hpp)
if(NOT headers)
  message(FATAL_ERROR "consumer test: no headers installed under ${prefix}/include/gimbal")
endif()
foreach(header ${headers})
  file(STRINGS ${header} includes REGEX "#include.*xsimd")
  if(includes)
    message(FATAL_ERROR "consumer test: installed header ${header} includes xsimd: ${includes}")
  endif()
endforeach()

# The README's usage example (its first ```cpp block) is built and run too, so that it cannot rot.
file(READ ${README} readme)
string(FIND "${readme}" "```cpp\n" example_begin)
if(example_begin EQUAL -1)
  message(FATAL_ERROR "consumer test: no ```cpp block in ${README}")
endif()
math(EXPR example_begin "${example_begin} + 7")
string(SUBSTRING "${readme}" ${example_begin} -1 example)
string(FIND "${example}" "```" example_end)
string(SUBSTRING "${example}" 0 ${example_end} example)
file(WRITE ${WORK_DIR}/readme_example.cpp "${example}")

# 2. Configure and build the consumer against the prefix only (no package registry, no build tree).
string(REPLACE ";" "\\;" search_path "${prefix};${EXTRA_PREFIX_PATH}")
run(configure ${CMAKE_COMMAND} -S ${PROJECT_DIR} -B ${WORK_DIR}/build -G ${GENERATOR}
    -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_BUILD_TYPE=${BUILD_TYPE} "-DCMAKE_PREFIX_PATH=${search_path}"
    "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${LINKER_FLAGS}" "-DCMAKE_BUILD_RPATH=${BUILD_RPATH}"
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DGIMBAL_EXPECTED_PREFIX=${prefix}
    -DGIMBAL_EXPECTED_VERSION=${EXPECTED_VERSION} -DGIMBAL_README_EXAMPLE=${WORK_DIR}/readme_example.cpp)
run(build ${CMAKE_COMMAND} --build ${WORK_DIR}/build --config ${BUILD_TYPE})

# 3. Run it and check its output.
find_program(app NAMES app PATHS ${WORK_DIR}/build ${WORK_DIR}/build/${BUILD_TYPE} NO_DEFAULT_PATH)
if(NOT app)
  message(FATAL_ERROR "consumer test: the consumer executable was not built")
endif()
run(run ${app})
if(NOT last_output MATCHES "active target: (scalar|sse2|avx2|avx512)\n")
  message(FATAL_ERROR "consumer test: no active target in the output:\n${last_output}")
endif()
if(NOT last_output MATCHES "yaw 90 deg maps x to \\(0, 1, 0\\)\n")
  message(FATAL_ERROR "consumer test: wrong rotation in the output:\n${last_output}")
endif()
if(NOT last_output MATCHES "consumer ok\n")
  message(FATAL_ERROR "consumer test: the consumer did not finish:\n${last_output}")
endif()
message(STATUS "consumer output:\n${last_output}")

find_program(readme_example NAMES readme_example PATHS ${WORK_DIR}/build ${WORK_DIR}/build/${BUILD_TYPE}
             NO_DEFAULT_PATH)
if(NOT readme_example)
  message(FATAL_ERROR "consumer test: the README example was not built")
endif()
run(readme_example ${readme_example})
# yaw 1, pitch -0.2, roll 0.3: R(0,1) = cos(1) sin(-0.2) sin(0.3) - sin(1) cos(0.3) = -0.835610...
if(NOT last_output MATCHES "R\\(0,1\\) of the second: -0\\.8356[01][0-9]* on (sse2|avx2|avx512|scalar)\n")
  message(FATAL_ERROR "consumer test: the README example printed something else:\n${last_output}")
endif()
message(STATUS "README example output:\n${last_output}")
