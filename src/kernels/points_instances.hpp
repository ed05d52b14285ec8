// Kernel: instance transforms T(t) R(a, b, c) S(s) from angle triples, written as packed 4x4
// column-major (OpenGL, GLM, Vulkan) or 3x4 row-major (DirectX, Embree) matrices, for one target.
//
// The rotation is the core's compose_matrix (the same bits as euler_to_matrix); a scale multiplies
// column j of R by s_j. The R entry planes of W instances are then turned into W records in
// registers: a record is a row of 128-bit pieces (4 floats: one column of the 4x4 or one row of the
// 3x4; 2 doubles: half of one), and an in-lane transpose of the planes of one piece's entries (the
// 4x4 float transpose of _MM_TRANSPOSE4_PS, or one unpack of two double planes) leaves each
// instance's piece in one 128-bit lane, stored from there (non-temporal when streaming). No scalar
// copies, no block in memory: 8 shuffles per 4 float planes, then one 16-byte store per piece (for
// AVX-512 float 4x4 records, 8 more shuffles per 4 records and one 64-byte store per record).
#pragma once

#include <algorithm>
#include <cstddef>
#include <limits>
#include <type_traits>
#include <utility>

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

// 128-bit piece L of v to p (unaligned; with Stream, p is 16-byte aligned and the store non-temporal).
template <class T, class A, int L, bool Stream>
GIMBAL_KERNEL_INLINE void store_piece(T* p, batch<T, A> v) noexcept {
  if constexpr (std::is_same_v<T, float>) {
    __m128 piece;
    if constexpr (is_avx512<A>) piece = _mm512_extractf32x4_ps(v, L);
    else if constexpr (std::is_base_of_v<xsimd::avx, A>) piece = _mm256_extractf128_ps(v, L);
    else piece = v;
    if constexpr (Stream) _mm_stream_ps(p, piece);
    else _mm_storeu_ps(p, piece);
  } else {
    __m128d piece;
    if constexpr (is_avx512<A>) piece = _mm512_extractf64x2_pd(v, L);
    else if constexpr (std::is_base_of_v<xsimd::avx, A>) piece = _mm256_extractf128_pd(v, L);
    else piece = v;
    if constexpr (Stream) _mm_stream_pd(p, piece);
    else _mm_storeu_pd(p, piece);
  }
}

// In-lane unpacks (per 128-bit lane on every target, as the instructions are): High picks the
// upper halves of each lane of x and y, interleaved.
template <class T, class A, bool High>
GIMBAL_KERNEL_INLINE batch<T, A> unpack(batch<T, A> x, batch<T, A> y) noexcept {
  constexpr bool f = std::is_same_v<T, float>;
  if constexpr (is_avx512<A>) {
    if constexpr (f) return High ? _mm512_unpackhi_ps(x, y) : _mm512_unpacklo_ps(x, y);
    else return High ? _mm512_unpackhi_pd(x, y) : _mm512_unpacklo_pd(x, y);
  } else if constexpr (std::is_base_of_v<xsimd::avx, A>) {
    if constexpr (f) return High ? _mm256_unpackhi_ps(x, y) : _mm256_unpacklo_ps(x, y);
    else return High ? _mm256_unpackhi_pd(x, y) : _mm256_unpacklo_pd(x, y);
  } else {
    if constexpr (f) return High ? _mm_unpackhi_ps(x, y) : _mm_unpacklo_ps(x, y);
    else return High ? _mm_unpackhi_pd(x, y) : _mm_unpacklo_pd(x, y);
  }
}
// The same on float planes taken as pairs of floats (the second step of the 4x4 transpose).
template <class A, bool High>
GIMBAL_KERNEL_INLINE batch<float, A> unpack_pairs(batch<float, A> x, batch<float, A> y) noexcept {
  using D = batch<double, A>;
  return xsimd::bitwise_cast<batch<float, A>>(unpack<double, A, High>(xsimd::bitwise_cast<D>(x), xsimd::bitwise_cast<D>(y)));
}

// AVX-512 float 4x4 records are one batch each: the four pieces of a record are put together by a
// 4x4 transpose of 128-bit lanes and stored whole. Streaming that way needs 64-byte aligned
// records; 16-byte aligned ones stream piece by piece.
template <class T, class A, std::size_t R>
inline constexpr bool whole_records = is_avx512<A> && std::is_same_v<T, float> && R == 16;

// W records of R entries at out from the entry planes e[0..R-1] (e[k] lane i = entry k of record i).
// Pieces are stored record after record, so that each cache line is complete before the next is
// begun (measured: non-temporal stores in another order ran at 0.15 of memcpy at 10^7).
template <class T, class A, std::size_t R, bool Stream, bool Whole>
GIMBAL_KERNEL_INLINE void store_records(const batch<T, A> (&e)[R], T* out) noexcept {
  using B = batch<T, A>;
  constexpr std::size_t W = B::size;
  constexpr std::size_t P = 16 / sizeof(T);  // entries per piece
  constexpr std::size_t G = R / P;           // pieces per record
  // r[g][k], lane L = piece g of record P * L + k.
  B r[G][P];
  for (std::size_t g = 0; g < G; ++g) {
    if constexpr (P == 4) {
      const B t0 = unpack<T, A, false>(e[4 * g], e[4 * g + 1]), t1 = unpack<T, A, false>(e[4 * g + 2], e[4 * g + 3]);
      const B t2 = unpack<T, A, true>(e[4 * g], e[4 * g + 1]), t3 = unpack<T, A, true>(e[4 * g + 2], e[4 * g + 3]);
      r[g][0] = unpack_pairs<A, false>(t0, t1);
      r[g][1] = unpack_pairs<A, true>(t0, t1);
      r[g][2] = unpack_pairs<A, false>(t2, t3);
      r[g][3] = unpack_pairs<A, true>(t2, t3);
    } else {
      r[g][0] = unpack<T, A, false>(e[2 * g], e[2 * g + 1]);
      r[g][1] = unpack<T, A, true>(e[2 * g], e[2 * g + 1]);
    }
  }
  if constexpr (Whole) {
    static_assert(whole_records<T, A, R>);
    // Each store is a whole record, a whole line when streaming: the order does not matter.
    for (std::size_t k = 0; k < 4; ++k) {
      const __m512 u0 = _mm512_shuffle_f32x4(r[0][k], r[1][k], 0x44), u1 = _mm512_shuffle_f32x4(r[0][k], r[1][k], 0xEE);
      const __m512 u2 = _mm512_shuffle_f32x4(r[2][k], r[3][k], 0x44), u3 = _mm512_shuffle_f32x4(r[2][k], r[3][k], 0xEE);
      const B rec[4] = {_mm512_shuffle_f32x4(u0, u2, 0x88), _mm512_shuffle_f32x4(u0, u2, 0xDD),
                        _mm512_shuffle_f32x4(u1, u3, 0x88), _mm512_shuffle_f32x4(u1, u3, 0xDD)};  // rec[L]: 4L + k
      for (std::size_t L = 0; L < 4; ++L) {
        if constexpr (Stream) store_stream<T, A>(out + R * (4 * L + k), rec[L]);
        else rec[L].store_unaligned(out + R * (4 * L + k));
      }
    }
  } else {
    [&]<std::size_t... L>(std::index_sequence<L...>) {
      (
          [&] {
            for (std::size_t k = 0; k < P; ++k)
              for (std::size_t g = 0; g < G; ++g)
                store_piece<T, A, L, Stream>(out + R * (P * L + k) + P * g, r[g][k]);
          }(),
          ...);
    }(std::make_index_sequence<W / P>{});
  }
}

// W instances from angles la, lb, lc, translations lt (packed, or null) and scales ls (scale_components
// per instance) to W records at out.
template <class T, class A, class Seq, int Layout, bool Stream, bool Whole>
GIMBAL_KERNEL_INLINE void instance_block(const T* la, const T* lb, const T* lc, const T* lt, const T* ls,
                                         int scale_components, T* out) noexcept {
  using B = batch<T, A>;
  using Record = instance_record<Layout>;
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
  // A non-finite angle made all nine entries of m NaN (compose_matrix_slow), so m[0] tells; a scale
  // cannot overflow them (|entry| <= 1, scrubbed scales). Such an instance, or one with a non-finite
  // translation or scale, is NaN as a whole.
  ok = ok && points::finite_probe<T, A>(t[0], t[1], t[2]) && points::finite_lanes<T, A>(m[0]);
  if (!xsimd::all(ok)) [[unlikely]] {
    const B nan(std::numeric_limits<T>::quiet_NaN());
    for (auto& e : m) e = xsimd::select(ok, e, nan);
    for (auto& e : t) e = xsimd::select(ok, e, nan);
  }
  B entries[R];
  for (std::size_t row = 0; row < 3; ++row) {
    for (std::size_t col = 0; col < 3; ++col) entries[Record::at(row, col)] = m[3 * row + col];
    entries[Record::at(row, 3)] = t[row];
  }
  if constexpr (R == 16) {  // the bottom row (0, 0, 0, 1)
    for (std::size_t col = 0; col < 4; ++col) entries[Record::at(3, col)] = B(T(col == 3 ? 1 : 0));
  }
  store_records<T, A, R, Stream, Whole>(entries, out);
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
  instance_block<T, A, Seq, Layout, false, whole_records<T, A, R>>(la, lb, lc, translation ? lt : nullptr, ls, scale_components, block);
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
  constexpr bool can_be_whole = whole_records<T, A, R>;
  const auto batch_of = [=](std::size_t i, auto streaming, auto whole) GIMBAL_LAMBDA_INLINE {
    instance_block<T, A, Seq, Layout, decltype(streaming)::value, decltype(whole)::value>(
        a + i, b + i, c + i, translation ? translation + 3 * i : nullptr, scale ? scale + scale_stride * i : nullptr,
        scale_components, out + R * i);
  };

  std::size_t i = 0;
  if (stream) {
    // Records are a multiple of 16 bytes (pieces), so the head is all (aligned) or nothing.
    if (can_be_whole && aligned_from<A>(out, R, W, sizeof(B)) == 0) {
      for (; i + W <= n; i += W) batch_of(i, std::true_type{}, std::bool_constant<can_be_whole>{});
      stream_fence<A>();
    } else if (aligned_from<A>(out, R, W, 16) == 0) {
      for (; i + W <= n; i += W) batch_of(i, std::true_type{}, std::false_type{});
      stream_fence<A>();
    }
  }
  for (; i + W <= n; i += W) batch_of(i, std::false_type{}, std::bool_constant<can_be_whole>{});
  if (i < n) padded(i, n - i);
}

}  // namespace gimbal::kernels::points
