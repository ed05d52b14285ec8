find_package(GTest REQUIRED)
include(GoogleTest)

# Every tests/test_*.cpp goes into one GoogleTest binary; each test is its own ctest entry.
file(GLOB GIMBAL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(gimbal_tests ${GIMBAL_TEST_SOURCES})
target_link_libraries(gimbal_tests PRIVATE gimbal::gimbal gimbal_flags GTest::gtest GTest::gtest_main)
target_include_directories(gimbal_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(gimbal_tests PRIVATE GIMBAL_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(gimbal_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# Areas with their own build rules (CLI, fuzzers, accuracy, consumer) add them in their folder.
foreach(area cli consumer accuracy fuzz soak)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
