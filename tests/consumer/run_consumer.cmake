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

# 2. Configure and build the consumer against the prefix only (no package registry, no build tree).
run(configure ${CMAKE_COMMAND} -S ${PROJECT_DIR} -B ${WORK_DIR}/build -G ${GENERATOR}
    -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_BUILD_TYPE=${BUILD_TYPE} -DCMAKE_PREFIX_PATH=${prefix}
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DGIMBAL_EXPECTED_PREFIX=${prefix}
    -DGIMBAL_EXPECTED_VERSION=${EXPECTED_VERSION})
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
