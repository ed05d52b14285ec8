// Kernel: instance transforms T(t) R(a, b, c) S(s) from angle triples, written as packed 4x4
// column-major (OpenGL, GLM, Vulkan) or 3x4 row-major (DirectX, Embree) matrices, for one target.
//
// The rotation is the core's compose_matrix (the same bits as euler_to_matrix); a scale multiplies
// column j of R by s_j; the entries of W instances are then turned from planes into records through
// an L1-resident local block, and the block goes out with whole-batch stores (non-temporal when
// streaming and the output is batch-aligned at that point).
#pragma once

#include <algorithm>
#include <cstddef>
#include <limits>

#include "points.hpp"

namespace gimbal::kernels::points {

// Record layout: index of entry (row, col) of the affine matrix, and the record length.
template <int Layout>
struct instance_record;
template <>
struct instance_record<0> {  // 4x4 column-major
  static constexpr std::size_t size = 16;
  static constexpr std::size_t at(std::size_t row, std::size_t col) { return 4 * col + row; }
};
template <>
struct instance_record<1> {  // 3x4 row-major
  static constexpr std::size_t size = 12;
  static constexpr std::size_t at(std::size_t row, std::size_t col) { return 4 * row + col; }
};

// W instances from angles la, lb, lc, translations lt (packed, or null) and scales ls (scale_components
// per instance) to a block of W records.
template <class T, class A, class Seq, int Layout>
void instance_block(const T* la, const T* lb, const T* lc, const T* lt, const T* ls, int scale_components,
                    T* block) noexcept {
  using B = batch<T, A>;
  using Record = instance_record<Layout>;
  constexpr std::size_t W = B::size;
  constexpr std::size_t R = Record::size;
  B m[9];
  compose_matrix<T, A, Seq>(B::load_unaligned(la), B::load_unaligned(lb), B::load_unaligned(lc), m);
  // Scales are checked (quietly) before they multiply m: a lane with an infinite scale gets a zero
  // one, so that 0 * Inf never raises FE_INVALID, and is made NaN below.
  auto ok = typename B::batch_bool_type(true);
  if (scale_components == 1) {
    B s = B::load_unaligned(ls);
    ok = points::finite_lanes<T, A>(s);
    points::scrub<T, A>(ok, s);
    for (auto& e : m) e = e * s;
  } else if (scale_components == 3) {
    B s[3];
    xyz::load<T, A>(ls, s[0], s[1], s[2]);
    ok = points::finite_probe<T, A>(s[0], s[1], s[2]);
    for (auto& v : s) points::scrub<T, A>(ok, v);
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 3; ++col) m[3 * row + col] = m[3 * row + col] * s[col];
  }
  B t[3] = {B(T(0)), B(T(0)), B(T(0))};
  if (lt) xyz::load<T, A>(lt, t[0], t[1], t[2]);
  // A non-finite angle already made m NaN; a non-finite translation or scale makes the whole
  // instance NaN as well.
  ok = ok && points::finite_probe<T, A>(t[0], t[1], t[2]);
  for (const auto& e : m) ok = ok && points::finite_lanes<T, A>(e);
  if (!xsimd::all(ok)) [[unlikely]] {
    const B nan(std::numeric_limits<T>::quiet_NaN());
    for (auto& e : m) e = xsimd::select(ok, e, nan);
    for (auto& e : t) e = xsimd::select(ok, e, nan);
  }
  alignas(64) T planes[R][W];
  for (std::size_t row = 0; row < 3; ++row) {
    for (std::size_t col = 0; col < 3; ++col) m[3 * row + col].store_aligned(planes[Record::at(row, col)]);
    t[row].store_aligned(planes[Record::at(row, 3)]);
  }
  if constexpr (R == 16) {  // the bottom row (0, 0, 0, 1)
    for (std::size_t col = 0; col < 4; ++col)
      std::fill(std::begin(planes[Record::at(3, col)]), std::end(planes[Record::at(3, col)]), T(col == 3 ? 1 : 0));
  }
  for (std::size_t k = 0; k < W; ++k)
    for (std::size_t e = 0; e < R; ++e) block[k * R + e] = planes[e][k];
}

// The tail (or head) through the same code: count < W instances from a zero-padded copy.
template <class T, class A, class Seq, int Layout>
void instance_padded(const T* a, const T* b, const T* c, const T* translation, const T* scale, int scale_components,
                     T* out, std::size_t count) noexcept {
  constexpr std::size_t W = batch<T, A>::size;
  constexpr std::size_t R = instance_record<Layout>::size;
  const std::size_t scale_stride = static_cast<std::size_t>(scale_components);
  alignas(64) T la[W] = {}, lb[W] = {}, lc[W] = {}, lt[3 * W] = {}, ls[3 * W] = {};
  std::copy(a, a + count, la);
  std::copy(b, b + count, lb);
  std::copy(c, c + count, lc);
  if (translation) std::copy(translation, translation + 3 * count, lt);
  if (scale) std::copy(scale, scale + scale_stride * count, ls);
  alignas(64) T block[R * W];
  instance_block<T, A, Seq, Layout>(la, lb, lc, translation ? lt : nullptr, ls, scale_components, block);
  std::copy(block, block + R * count, out);
}

template <class T, class A, class Seq, int Layout>
void instance_matrices(const T* a, const T* b, const T* c, const T* translation, const T* scale,
                       int scale_components, T* out, std::size_t n, bool stream) noexcept {
  using B = batch<T, A>;
  constexpr std::size_t W = B::size;
  constexpr std::size_t R = instance_record<Layout>::size;
  const std::size_t scale_stride = static_cast<std::size_t>(scale_components);
  const auto padded = [=](std::size_t i, std::size_t count) {
    instance_padded<T, A, Seq, Layout>(a + i, b + i, c + i, translation ? translation + 3 * i : nullptr,
                                       scale ? scale + scale_stride * i : nullptr, scale_components, out + R * i,
                                       count);
  };
  const auto whole = [=](std::size_t i, bool streaming) {
    alignas(64) T block[R * W];
    instance_block<T, A, Seq, Layout>(a + i, b + i, c + i, translation ? translation + 3 * i : nullptr,
                                      scale ? scale + scale_stride * i : nullptr, scale_components, block);
    for (std::size_t v = 0; v < R; ++v) {
      const B part = B::load_aligned(block + v * W);
      if (streaming) store_stream<T, A>(out + R * i + v * W, part);
      else part.store_unaligned(out + R * i + v * W);
    }
  };

  std::size_t i = 0;
  if (stream) {
    const std::size_t head = aligned_from<A>(out, R, W, sizeof(B));
    if (head != no_alignment) {
      i = std::min(head, n);
      if (i) padded(0, i);
      for (; i + W <= n; i += W) whole(i, true);
      stream_fence<A>();
    }
  }
  for (; i + W <= n; i += W) whole(i, false);
  if (i < n) padded(i, n - i);
}

}  // namespace gimbal::kernels::points
