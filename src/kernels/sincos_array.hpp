// Kernel: sincos over arrays (the public gimbal::sincos, and the tests' window on the SIMD sincos).
#pragma once

#include <cstddef>

#include "sincos.hpp"

namespace gimbal::kernels {

template <class T, class A>
void sincos_array(const T* x, T* sin_out, T* cos_out, std::size_t n) noexcept {
  using B = batch<T, A>;
  constexpr std::size_t W = B::size;
  std::size_t i = 0;
  for (; i + W <= n; i += W) {
    B s, c;
    sincos<T, A>(B::load_unaligned(x + i), s, c);
    s.store_unaligned(sin_out + i);
    c.store_unaligned(cos_out + i);
  }
  if (i < n) {  // the tail through the same code, on a padded copy
    alignas(64) T lx[W] = {}, ls[W], lc[W];
    for (std::size_t k = 0; k < n - i; ++k) lx[k] = x[i + k];
    B s, c;
    sincos<T, A>(B::load_aligned(lx), s, c);
    s.store_aligned(ls);
    c.store_aligned(lc);
    for (std::size_t k = 0; k < n - i; ++k) sin_out[i + k] = ls[k], cos_out[i + k] = lc[k];
  }
}

}  // namespace gimbal::kernels
