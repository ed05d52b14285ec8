// Internal: the pieces the plane-to-plane batch calls (quaternion.cpp, decompose.cpp) share:
// argument names for messages, raw pointers of plane arrays, the chunked run.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "gimbal/exec.hpp"
#include "parallel.hpp"
#include "validate.hpp"

namespace gimbal::detail {

inline constexpr const char* quat_in_names[4] = {"q[0] (x)", "q[1] (y)", "q[2] (z)", "q[3] (w)"};
inline constexpr const char* matrix_in_names[9] = {"m[0]", "m[1]", "m[2]", "m[3]", "m[4]",
                                                   "m[5]", "m[6]", "m[7]", "m[8]"};
inline constexpr const char* quat_out_names[4] = {"out[0] (x)", "out[1] (y)", "out[2] (z)", "out[3] (w)"};
inline constexpr const char* matrix_out_names[9] = {"out[0]", "out[1]", "out[2]", "out[3]", "out[4]",
                                                    "out[5]", "out[6]", "out[7]", "out[8]"};

template <class T, std::size_t N>
void name_planes(arg* args, const std::array<std::span<T>, N>& planes, const char* const (&names)[N]) {
  for (std::size_t k = 0; k < N; ++k) args[k] = arg(names[k], planes[k]);
}

// Runs kernel(in, out, count) on each chunk of the fixed grid over [0, n), the planes offset to it.
template <class T, std::size_t In, std::size_t Out, class Kernel>
void run_planes(std::size_t n, const exec& options, const std::array<const T*, In>& in,
                const std::array<T*, Out>& out, const Kernel& kernel) {
  for_each_chunk(n, options, 2 * chunk_elements, [&](std::size_t begin, std::size_t end) {
    const T* src[In];
    T* dst[Out];
    for (std::size_t k = 0; k < In; ++k) src[k] = in[k] + begin;
    for (std::size_t k = 0; k < Out; ++k) dst[k] = out[k] + begin;
    kernel(src, dst, end - begin);
  });
}

// Whether the planes all start at the same offset within a 4 KiB page: the condition under which
// the default streams (non-temporal stores into planes at different page offsets ran slower than
// normal ones here; see matrix.cpp and quaternion.cpp).
template <class T, std::size_t N>
bool same_page_offset(const std::array<std::span<T>, N>& planes) noexcept {
  const std::uintptr_t offset = reinterpret_cast<std::uintptr_t>(planes[0].data()) % 4096;
  for (std::size_t k = 1; k < N; ++k)
    if (reinterpret_cast<std::uintptr_t>(planes[k].data()) % 4096 != offset) return false;
  return true;
}

template <class T, std::size_t N>
std::array<const T*, N> data_of(const std::array<std::span<const T>, N>& planes) {
  std::array<const T*, N> p;
  for (std::size_t k = 0; k < N; ++k) p[k] = planes[k].data();
  return p;
}
template <class T, std::size_t N>
std::array<T*, N> data_of(const std::array<std::span<T>, N>& planes) {
  std::array<T*, N> p;
  for (std::size_t k = 0; k < N; ++k) p[k] = planes[k].data();
  return p;
}
}  // namespace gimbal::detail
