// SSE2 kernels (x86-64 baseline). Built with the flags in src/CMakeLists.txt.
#include "../kernels/make_table.hpp"

namespace gimbal::detail {
extern const kernel_table sse2_table = kernels::make_table<xsimd::sse2>(simd_target::sse2);
}
