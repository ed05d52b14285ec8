# Compiler flags shared by gimbal's own targets.
#
# Kernels are never built with fast-math flags (they break NaN handling and the range reduction), and
# floating-point contraction is off so that a*b+c is contracted only where the code says fmadd.
# Per-target ISA flags live on the target translation units (src/CMakeLists.txt), never on the
# library as a whole: the library must run on any x86-64.
set(GIMBAL_CXX_STANDARD 20)

add_library(gimbal_flags INTERFACE)
target_compile_features(gimbal_flags INTERFACE cxx_std_20)
target_compile_options(gimbal_flags INTERFACE -ffp-contract=off)
if(GIMBAL_DEVELOPER_WARNINGS)
  target_compile_options(gimbal_flags INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                                -Wold-style-cast -Wcast-align -Woverloaded-virtual)
endif()
if(GIMBAL_WERROR)
  target_compile_options(gimbal_flags INTERFACE -Werror)
endif()
