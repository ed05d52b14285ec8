// AVX2 + FMA kernels. Built with -mavx2 -mfma (src/CMakeLists.txt); run only where the CPU has both.
#include "../kernels/make_table.hpp"

namespace gimbal::detail {
extern const kernel_table avx2_table = kernels::make_table<xsimd::fma3<xsimd::avx2>>(simd_target::avx2);
}
