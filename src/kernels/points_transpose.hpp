// Packed xyz <-> three planes, in registers: W points are 3 batches v0, v1, v2 (element e = 3k + c is
// component c of point k, held in batch e / W, lane e % W). W is a power of two, so W is not a
// multiple of 3 and, for a fixed component c, the lanes l of batch v with (W v + l) % 3 == c are a
// different residue class for each v: the three batches hold component c in disjoint lanes.
//   load:  blend v0, v1, v2 on those lanes (2 blends), then one in-batch permute puts point k in
//          lane k (it sits in lane (3k + c) % W).
//   store: the inverse: one permute per component, then 2 blends per output batch.
// That is 3 permutes and 6 blends each way (SSE2 blends are and/andnot/or), with no gathers and no
// cross-batch (two-source) permutes: the same few instructions on every target.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "simd.hpp"

namespace gimbal::kernels::xyz {

template <class T>
using index_for = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;

// Lane l of batch V holds component C.
template <int V, int C>
struct lanes_of {
  static constexpr bool get(std::size_t lane, std::size_t width) { return (width * V + lane) % 3 == C; }
};
// Load: lane k takes the lane where component C of point k sits.
template <int C>
struct gather_index {
  static constexpr std::size_t get(std::size_t lane, std::size_t width) { return (3 * lane + C) % width; }
};
// Store: lane l (holding component C for the batch V whose residue class it is) takes point
// (W V + l) / 3, V being the batch in which lane l holds component C.
template <int C>
struct scatter_index {
  static constexpr std::size_t get(std::size_t lane, std::size_t width) {
    for (std::size_t v = 0; v < 3; ++v)
      if ((width * v + lane) % 3 == C) return (width * v + lane) / 3 % width;
    return 0;
  }
};

// The lanes of lanes_of<V, C> as an immediate bit mask (bit l = lane l).
template <class T, class A, int V, int C>
constexpr unsigned lane_bits() noexcept {
  constexpr std::size_t W = batch<T, A>::size;
  unsigned bits = 0;
  for (std::size_t l = 0; l < W; ++l)
    if (lanes_of<V, C>::get(l, W)) bits |= 1u << l;
  return bits;
}

// Lanes in lanes_of<V, C> from `in`, the others from `out`: one immediate blend on AVX (vblendps) and
// AVX-512 (a constant k-mask). xsimd 8.1's select on a batch_bool_constant builds the AVX-512 mask at
// run time, which made this kernel compute-bound; SSE2 has no blend, and/andnot/or it is.
template <class T, class A, int V, int C>
inline batch<T, A> blend_lanes(batch<T, A> in, batch<T, A> out) noexcept {
  constexpr unsigned bits = lane_bits<T, A, V, C>();
  if constexpr (is_avx512<A>) {
    if constexpr (std::is_same_v<T, float>) return _mm512_mask_blend_ps(static_cast<__mmask16>(bits), out, in);
    else return _mm512_mask_blend_pd(static_cast<__mmask8>(bits), out, in);
  } else if constexpr (std::is_base_of_v<xsimd::avx, A>) {
    if constexpr (std::is_same_v<T, float>) return _mm256_blend_ps(out, in, bits);
    else return _mm256_blend_pd(out, in, bits);
  } else {
    return xsimd::select(xsimd::make_batch_bool_constant<batch<T, A>, lanes_of<V, C>>(), in, out);
  }
}

template <class T, class A, int C>
inline batch<T, A> component(batch<T, A> v0, batch<T, A> v1, batch<T, A> v2) noexcept {
  const batch<T, A> mixed = blend_lanes<T, A, 0, C>(v0, blend_lanes<T, A, 1, C>(v1, v2));
  return xsimd::swizzle(mixed, xsimd::make_batch_constant<batch<index_for<T>, A>, gather_index<C>>());
}

template <class T, class A, int V>
inline batch<T, A> interleaved(batch<T, A> sx, batch<T, A> sy, batch<T, A> sz) noexcept {
  return blend_lanes<T, A, V, 0>(sx, blend_lanes<T, A, V, 1>(sy, sz));
}

// W packed points at p (3W elements, any alignment of T) to planes x, y, z.
template <class T, class A>
GIMBAL_KERNEL_INLINE void load(const T* p, batch<T, A>& x, batch<T, A>& y, batch<T, A>& z) noexcept {
  using B = batch<T, A>;
  constexpr std::size_t W = B::size;
  const B v0 = B::load_unaligned(p), v1 = B::load_unaligned(p + W), v2 = B::load_unaligned(p + 2 * W);
  x = component<T, A, 0>(v0, v1, v2);
  y = component<T, A, 1>(v0, v1, v2);
  z = component<T, A, 2>(v0, v1, v2);
}

// Planes x, y, z to W packed points at p. Stream: p is sizeof(batch)-aligned; non-temporal stores.
template <class T, class A, bool Stream>
GIMBAL_KERNEL_INLINE void store(T* p, batch<T, A> x, batch<T, A> y, batch<T, A> z) noexcept {
  using B = batch<T, A>;
  using I = batch<index_for<T>, A>;
  constexpr std::size_t W = B::size;
  const B sx = xsimd::swizzle(x, xsimd::make_batch_constant<I, scatter_index<0>>());
  const B sy = xsimd::swizzle(y, xsimd::make_batch_constant<I, scatter_index<1>>());
  const B sz = xsimd::swizzle(z, xsimd::make_batch_constant<I, scatter_index<2>>());
  const B v0 = interleaved<T, A, 0>(sx, sy, sz), v1 = interleaved<T, A, 1>(sx, sy, sz),
          v2 = interleaved<T, A, 2>(sx, sy, sz);
  if constexpr (Stream) {
    store_stream<T, A>(p, v0);
    store_stream<T, A>(p + W, v1);
    store_stream<T, A>(p + 2 * W, v2);
  } else {
    v0.store_unaligned(p);
    v1.store_unaligned(p + W);
    v2.store_unaligned(p + 2 * W);
  }
}

}  // namespace gimbal::kernels::xyz
