# The soak test: random calls of every kernel, sizes, conventions, targets and thread counts from
# several threads at once, every result checked against the reference, for a bounded time.
# ctest runs a short one (label soak; it is also how the TSan build exercises concurrent callers);
# tools/check --soak SECONDS runs it for longer.
add_executable(gimbal_soak soak.cpp)
target_link_libraries(gimbal_soak PRIVATE gimbal::gimbal gimbal_flags)
add_test(NAME soak.short COMMAND gimbal_soak --seconds 10)
set_tests_properties(soak.short PROPERTIES LABELS soak TIMEOUT 300)
