// Kernel: a rigid transform applied to interleaved vertices (position, optional normal, optional
// tangent xyz + w), for one target.
//
// Vertices have any stride and the attributes any byte offset, so a batch of W vertices is moved
// between memory and registers through small local planes (memcpy per attribute: no alignment is
// assumed, and no byte outside the attribute's 3 components is read or written). The arithmetic is
// the same SIMD code as for packed points; the tail runs it on a zero-padded batch.
// In place, only the xyz of each attribute is written (the tangent's w and every other byte are
// not). Out of place, each batch of vertices is first copied whole (so the other bytes come from
// in), then its attributes are overwritten while those lines are still in L1.
#pragma once

#include <cstddef>
#include <cstring>

#include "points.hpp"

namespace gimbal::kernels::points {

template <class T, class A, bool Translate>
inline void transform_attribute(const fixed_rotation<T, A, Translate>& rotation, const std::byte* in, std::byte* out,
                                std::size_t count, std::size_t stride, std::size_t offset) noexcept {
  using B = batch<T, A>;
  constexpr std::size_t W = B::size;
  alignas(64) T planes[3][W] = {};
  for (std::size_t k = 0; k < count; ++k)
    for (int c = 0; c < 3; ++c) std::memcpy(&planes[c][k], in + k * stride + offset + c * sizeof(T), sizeof(T));
  B x = B::load_aligned(planes[0]), y = B::load_aligned(planes[1]), z = B::load_aligned(planes[2]);
  rotation.apply(0, x, y, z);
  x.store_aligned(planes[0]);
  y.store_aligned(planes[1]);
  z.store_aligned(planes[2]);
  for (std::size_t k = 0; k < count; ++k)
    for (int c = 0; c < 3; ++c) std::memcpy(out + k * stride + offset + c * sizeof(T), &planes[c][k], sizeof(T));
}

template <class T, class A>
void transform_vertices(const T* rigid, const std::byte* in, std::byte* out, std::size_t n,
                        const detail::vertex_offsets& layout) noexcept {
  constexpr std::size_t W = batch<T, A>::size;
  const fixed_rotation<T, A, true> position(rigid);
  const fixed_rotation<T, A, false> direction(rigid);
  const std::size_t stride = layout.stride;
  for (std::size_t i = 0; i < n; i += W) {
    const std::size_t count = n - i < W ? n - i : W;
    const std::byte* src = in + i * stride;
    std::byte* dst = out + i * stride;
    if (src != dst) std::memcpy(dst, src, count * stride);
    transform_attribute<T, A>(position, src, dst, count, stride, layout.position);
    if (layout.normal != detail::no_attribute)
      transform_attribute<T, A>(direction, src, dst, count, stride, layout.normal);
    if (layout.tangent != detail::no_attribute)
      transform_attribute<T, A>(direction, src, dst, count, stride, layout.tangent);
  }
}

}  // namespace gimbal::kernels::points
