# A user of the installed gimbal package: nothing but find_package and the imported target.
cmake_minimum_required(VERSION 3.21)
project(gimbal_consumer LANGUAGES CXX)

find_package(gimbal CONFIG REQUIRED)

# The package found must be the one just installed, at the version just built.
if(GIMBAL_EXPECTED_PREFIX AND NOT gimbal_DIR MATCHES "^${GIMBAL_EXPECTED_PREFIX}/")
  message(FATAL_ERROR "found gimbal in ${gimbal_DIR}, not under ${GIMBAL_EXPECTED_PREFIX}")
endif()
if(GIMBAL_EXPECTED_VERSION AND NOT gimbal_VERSION VERSION_EQUAL GIMBAL_EXPECTED_VERSION)
  message(FATAL_ERROR "found gimbal ${gimbal_VERSION}, expected ${GIMBAL_EXPECTED_VERSION}")
endif()
if(NOT TARGET gimbal::gimbal)
  message(FATAL_ERROR "the gimbal package does not define gimbal::gimbal")
endif()

add_executable(app main.cpp)
target_link_libraries(app PRIVATE gimbal::gimbal)

if(GIMBAL_README_EXAMPLE)
  add_executable(readme_example ${GIMBAL_README_EXAMPLE})
  target_link_libraries(readme_example PRIVATE gimbal::gimbal)
endif()
