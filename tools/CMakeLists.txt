# The `gimbal` command-line tool (target gimbal_cli, installed as bin/gimbal).
add_executable(gimbal_cli
  gimbal/main.cpp
  gimbal/options.cpp
  gimbal/text_io.cpp
  gimbal/matrix_command.cpp
  gimbal/info_command.cpp)
target_link_libraries(gimbal_cli PRIVATE gimbal::gimbal gimbal_flags)
set_target_properties(gimbal_cli PROPERTIES OUTPUT_NAME gimbal)

if(GIMBAL_INSTALL)
  install(TARGETS gimbal_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
