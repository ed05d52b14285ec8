// Small layer over xsimd for the kernels: fused multiply-add that is really fused where the target
// has it, streaming stores, integer companion types. Everything here is a template on the xsimd
// architecture `A`, so each target translation unit gets its own copies (no ODR sharing between
// code compiled with different flags). Included only by kernel headers, never by public headers.
#pragma once

#include <xsimd/xsimd.hpp>

#include <bit>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include <immintrin.h>

// For the pieces of a hot loop body: GCC's inliner gives up on the larger ones (compose_matrix in the
// fused point kernels was an out-of-line call, with every batch spilled around it: half the speed).
// Only in optimised builds without sanitizers: there the speed is not the point, and forced
// inlining of instrumented code made single target TUs take over 15 minutes to compile (ASan, -O2
// -g). The arithmetic does not change (-ffp-contract=off, explicit fused multiply-adds).
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define GIMBAL_NO_FORCED_INLINE 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__) || !defined(__OPTIMIZE__)
#define GIMBAL_NO_FORCED_INLINE 1
#endif
#ifdef GIMBAL_NO_FORCED_INLINE
#define GIMBAL_KERNEL_INLINE inline
#define GIMBAL_LAMBDA_INLINE
#else
#define GIMBAL_KERNEL_INLINE [[gnu::always_inline]] inline
// The same for a lambda: `[&](int i) GIMBAL_LAMBDA_INLINE { ... }`.
#define GIMBAL_LAMBDA_INLINE __attribute__((always_inline))
#endif

namespace gimbal::kernels {

template <class T, class A>
using batch = xsimd::batch<T, A>;

template <class T>
using int_for = std::conditional_t<std::is_same_v<T, float>, std::int32_t, std::int64_t>;

template <class A>
inline constexpr bool is_avx512 = std::is_base_of_v<xsimd::avx512f, A>;
template <class A>
inline constexpr bool is_avx2_fma = std::is_base_of_v<xsimd::fma3<xsimd::avx2>, A> && !is_avx512<A>;
template <class A>
inline constexpr bool has_native_fma = is_avx512<A> || is_avx2_fma<A>;

// a * b + c. Fused on AVX2+FMA and AVX-512 (xsimd 8.1's avx512 fma is a separate mul and add);
// on SSE2 a rounded multiply then add.
template <class T, class A>
inline batch<T, A> fmadd(batch<T, A> a, batch<T, A> b, batch<T, A> c) noexcept {
  if constexpr (is_avx512<A>) {
    if constexpr (std::is_same_v<T, float>) return _mm512_fmadd_ps(a, b, c);
    else return _mm512_fmadd_pd(a, b, c);
  } else if constexpr (is_avx2_fma<A>) {
    if constexpr (std::is_same_v<T, float>) return _mm256_fmadd_ps(a, b, c);
    else return _mm256_fmadd_pd(a, b, c);
  } else {
    return a * b + c;
  }
}

// c - a * b.
template <class T, class A>
inline batch<T, A> fnmadd(batch<T, A> a, batch<T, A> b, batch<T, A> c) noexcept {
  if constexpr (is_avx512<A>) {
    if constexpr (std::is_same_v<T, float>) return _mm512_fnmadd_ps(a, b, c);
    else return _mm512_fnmadd_pd(a, b, c);
  } else if constexpr (is_avx2_fma<A>) {
    if constexpr (std::is_same_v<T, float>) return _mm256_fnmadd_ps(a, b, c);
    else return _mm256_fnmadd_pd(a, b, c);
  } else {
    return c - a * b;
  }
}

// -x by flipping the sign bit. Not xsimd 8.1's unary minus: on AVX-512 it is 0 - x, which gives
// +0 for x = +0 instead of -0 (and a lane's bits then depended on which path it took).
template <class T, class A>
inline batch<T, A> negate(batch<T, A> x) noexcept {
  return x ^ batch<T, A>(T(-0.0));
}

// NaN lanes. Not `x != x`: xsimd 8.1 compiles != with _CMP_NEQ_OQ on AVX and AVX-512, which is
// false for NaN (SSE2's cmpneq is true); == is ordered everywhere, so !(x == x) is right on all.
template <class T, class A>
inline auto is_nan(batch<T, A> x) noexcept {
  return !(x == x);
}

// Lanes with |x| <= limit (false for NaN), without raising FE_INVALID on NaN: AVX's
// _CMP_LE_OQ is quiet, but SSE2's cmpleps signals on any NaN, so SSE2 compares the bit patterns
// as integers (non-negative floats order like their bits; NaN's are above every number's).
// For double, SSE2 has no 64-bit integer compare: the high words decide, which admits |x| up to
// limit * (1 + 2^-20) (callers' limits leave room for that).
template <class T, class A>
inline auto quiet_abs_le(batch<T, A> x, T limit) noexcept {
  using B = batch<T, A>;
  if constexpr (is_avx512<A> || std::is_base_of_v<xsimd::avx, A>) {
    return xsimd::abs(x) <= B(limit);
  } else {
    using word = std::int32_t;
    const __m128i bits = xsimd::bitwise_cast<batch<word, A>>(x);
    const __m128i magnitude = _mm_and_si128(bits, _mm_set1_epi32(0x7fffffff));
    __m128i above;
    if constexpr (std::is_same_v<T, float>) {
      above = _mm_cmpgt_epi32(magnitude, _mm_set1_epi32(std::bit_cast<word>(limit)));
    } else {
      const auto limit_high = static_cast<word>(std::bit_cast<std::uint64_t>(limit) >> 32);
      const __m128i high = _mm_shuffle_epi32(magnitude, _MM_SHUFFLE(3, 3, 1, 1));
      above = _mm_cmpgt_epi32(high, _mm_set1_epi32(limit_high));
    }
    const __m128i ok = _mm_xor_si128(above, _mm_set1_epi32(-1));
    return typename B::batch_bool_type(static_cast<typename B::register_type>(xsimd::bitwise_cast<B>(batch<word, A>(ok))));
  }
}

// Bitwise select on full-width lane masks (all ones / all zeros): m ? x : y.
template <class T, class A>
inline batch<T, A> blend_bits(batch<T, A> m, batch<T, A> x, batch<T, A> y) noexcept {
  return (x & m) | (y & ~m);  // not xsimd::bitwise_andnot: its operand order differs between archs
}

// Per lane: the sign bit of `selector` set ? if_set : if_clear. One instruction on AVX2 (blendv).
// SSE2 and AVX2 only: AVX-512 code selects with mask registers (sincos.hpp, detail_avx512).
template <class T, class A>
inline batch<T, A> select_by_sign(batch<T, A> selector, batch<T, A> if_set, batch<T, A> if_clear) noexcept {
  static_assert(!is_avx512<A>);
  if constexpr (std::is_base_of_v<xsimd::avx, A>) {
    if constexpr (std::is_same_v<T, float>) return _mm256_blendv_ps(if_clear, if_set, selector);
    else return _mm256_blendv_pd(if_clear, if_set, selector);
  } else {
    __m128i m = _mm_srai_epi32(xsimd::bitwise_cast<batch<std::int32_t, A>>(selector), 31);
    if constexpr (std::is_same_v<T, double>) m = _mm_shuffle_epi32(m, _MM_SHUFFLE(3, 3, 1, 1));
    return blend_bits(xsimd::bitwise_cast<batch<T, A>>(batch<std::int32_t, A>(m)), if_set, if_clear);
  }
}

// Non-temporal store of a full batch to a sizeof(batch)-aligned address.
template <class T, class A>
inline void store_stream(T* p, batch<T, A> v) noexcept {
  if constexpr (is_avx512<A>) {
    if constexpr (std::is_same_v<T, float>) _mm512_stream_ps(p, v);
    else _mm512_stream_pd(p, v);
  } else if constexpr (std::is_base_of_v<xsimd::avx, A>) {
    if constexpr (std::is_same_v<T, float>) _mm256_stream_ps(p, v);
    else _mm256_stream_pd(p, v);
  } else {
    if constexpr (std::is_same_v<T, float>) _mm_stream_ps(p, v);
    else _mm_stream_pd(p, v);
  }
}

// Makes streaming stores visible to other threads (and ordered before later normal stores).
template <class A>
inline void stream_fence() noexcept {
  _mm_sfence();
}

}  // namespace gimbal::kernels
