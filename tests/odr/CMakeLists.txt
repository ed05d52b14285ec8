find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME odr.target_isolation
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_odr.py $<TARGET_FILE:gimbal>)
