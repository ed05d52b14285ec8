// AVX-512 (F, CD, DQ, BW, VL) kernels. Built with those flags (src/CMakeLists.txt); run only where
// the CPU and OS support all of them.
#include "../kernels/make_table.hpp"

namespace gimbal::detail {
extern const kernel_table avx512_table = kernels::make_table<xsimd::avx512bw>(simd_target::avx512);
}
