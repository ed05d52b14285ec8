// Lane-independent atan2(y, x) of a batch, in float and double.
//
// Why not xsimd::atan2: like its sincos it is not lane-independent (nor careful with the special
// cases' exception flags). Here a lane's result depends only on its own (y, x), with no branch at all:
//  1. NaN lanes are found on the bits (integer compares: no FP compare sees a NaN, so even a
//     signaling NaN raises nothing) and enter the arithmetic as zeros; they get a quiet NaN at the end.
//  2. n = min(|y|, |x|), d = max(|y|, |x|) (`swap` where |y| > |x|) and t = n / d in [0, 1], one
//     division. Lanes with n == d (both zero, both infinite, or |y| == |x|) divide 0 by 1 instead:
//     no 0/0 or Inf/Inf. A finite n over an infinite d is an exact 0.
//  3. atan(t) = t + t q(t^2), q a minimax polynomial on [0, 1] for the relative error of atan
//     (tools/gen_atan_coefficients.py: degree 9 in float, 22 in double); no second reduction,
//     which would add a division's and a subtraction's rounding to the reduced argument.
//  4. The quadrant: atan2 = k pi/2 + s t (1 + q) with k in {0, 1, 2}, s = +-1:
//       |y| <= |x|, x >= +0:  atan(t)           k = 0, s = +1
//       |y| >  |x|, x >= +0:  pi/2 - atan(t)    k = 1, s = -1
//       |y| >  |x|, x <= -0:  pi/2 + atan(t)    k = 1, s = +1
//       |y| <= |x|, x <= -0:  pi - atan(t)      k = 2, s = -1
//     (x's sign bit decides, so -0 counts as negative: atan2(+-0, -0) = +-pi). k pi/2 is carried
//     as hi + lo (the FMA split of pi/2 in trig_constants.inc, times k: exact); hi + s t is split
//     exactly into its rounded sum and error (Fast2Sum: |hi| >= t, or hi = 0), and the small terms
//     lo, that error and s t q are added to it last. So near +-pi (t tiny) the result is rounded
//     about once, and t's own rounding counts only with the weight atan'(t) t / atan2.
//  5. Lanes with |y| == |x| != 0 (both infinite included) get pi/4 or 3pi/4 rounded to T exactly;
//     the sign of y is put on the magnitude (so atan2(-0, x) = -0 or -pi), NaN lanes get NaN.
// Results are in [-pi, pi] rounded to T. No floating-point exception but inexact (and underflow,
// where t is subnormal) is raised for any input. Denormals are used as they are (nothing is
// flushed), and huge ratios are fine: t <= 1 always, and a t that underflows is the right answer.
// Accuracy is measured by tests/accuracy/atan2_*.cpp; include/gimbal/trig.hpp states the figures.
#pragma once

#include <limits>

#include "sincos.hpp"  // horner, trig constants, detail_avx512::blend

namespace gimbal::kernels {

template <class T>
struct atan2_constants;

// q(z) = z (c0 + c1 z + ... ), atan(t) = t + t q(t^2) on [0, 1]. From tools/gen_atan_coefficients.py
// (Remez exchange in mpmath for the relative error of atan, coefficients rounded to T one at a
// time from the lowest, the higher ones refitted after each).
template <>
struct atan2_constants<float> {
  // `gen_atan_coefficients.py float 9`: 2.64e-9 relative error in exact arithmetic (0.04 ulp).
  static constexpr float poly[] = {-0.33333298563957214f, 0.1999852955341339f,    -0.14264015853405f,
                                   0.10950877517461777f,  -0.08399277925491333f,  0.05788038671016693f,
                                   -0.03109530732035637f, 0.010867341421544552f,  -0.0017824058886617422f};
  static constexpr float half_pi_hi = trig::half_pi_fma_f[0];
  static constexpr float half_pi_lo = trig::half_pi_fma_f[1];
  static constexpr float quarter_pi = 0x1.921fb6p-1f;         // pi/4 rounded to float
  static constexpr float three_quarter_pi = 0x1.2d97c8p+1f;   // 3pi/4 rounded to float
  using bits = std::uint32_t;
  static constexpr bits magnitude = 0x7fffffffu, infinity = 0x7f800000u;
};

template <>
struct atan2_constants<double> {
  // `gen_atan_coefficients.py double 22 3` (refitting after the lowest 3 roundings only: each
  // refit is a long Remez run, and the higher coefficients' roundings matter little): 3.98e-18
  // relative error in exact arithmetic (0.04 ulp). Degree 20 gave 2.2e-17 with the same refits.
  static constexpr double poly[] = {
      -0.33333333333333326, 0.19999999999998289, -0.14285714285578038,
      0.1111111110560295, -0.0909090895665121, 0.07692305517039962,
      -0.06666641722708495, 0.058821415308093636, -0.05261791270181451,
      0.04755005806443194, -0.04320128180353734, 0.039102670211980224,
      -0.034662572660342075, 0.029294395467612838, -0.022792438919188425,
      0.01569711763845454, -0.009183932277126739, 0.004369208589918889,
      -0.0016051256701731889, 0.00042392672412007356, -7.125084498170026e-05,
      5.703026298846423e-06};
  static constexpr double half_pi_hi = trig::half_pi_fma_d[0];
  static constexpr double half_pi_lo = trig::half_pi_fma_d[1];
  static constexpr double quarter_pi = 0x1.921fb54442d18p-1;       // pi/4 rounded to double
  static constexpr double three_quarter_pi = 0x1.2d97c7f3321d2p+1;  // 3pi/4 rounded to double
  using bits = std::uint64_t;
  static constexpr bits magnitude = 0x7fffffffffffffffu, infinity = 0x7ff0000000000000u;
};

namespace detail_atan2 {

// Lanes where x is a NaN (quiet or signaling), from x's bits: |x| as an integer above infinity's.
// Integer compares only, so no FP compare ever sees a NaN (SSE2's and AVX's compares raise
// FE_INVALID on a signaling NaN, and SSE2's ordered ones on any NaN).
template <class T, class A>
GIMBAL_KERNEL_INLINE auto nan_lanes(batch<T, A> x) noexcept {
  using B = batch<T, A>;
  using I = batch<int_for<T>, A>;
  using K = atan2_constants<T>;
  const I magnitude = xsimd::bitwise_cast<I>(x) & I(static_cast<int_for<T>>(K::magnitude));
  const I inf(static_cast<int_for<T>>(K::infinity));
  if constexpr (is_avx512<A>) {
    if constexpr (std::is_same_v<T, float>) return typename B::batch_bool_type(_mm512_cmpgt_epi32_mask(magnitude, inf));
    else return typename B::batch_bool_type(_mm512_cmpgt_epi64_mask(magnitude, inf));
  } else {
    I above;
    if constexpr (std::is_base_of_v<xsimd::avx2, A>) {
      if constexpr (std::is_same_v<T, float>) above = _mm256_cmpgt_epi32(magnitude, inf);
      else above = _mm256_cmpgt_epi64(magnitude, inf);
    } else if constexpr (std::is_same_v<T, float>) {
      above = _mm_cmpgt_epi32(magnitude, inf);
    } else {
      // SSE2 has no 64-bit compare: NaN iff the high word is above infinity's, or equal to it with
      // a non-zero low word (infinity's low word is 0).
      const __m128i m = magnitude;
      const __m128i high = _mm_shuffle_epi32(m, _MM_SHUFFLE(3, 3, 1, 1));
      const __m128i low = _mm_shuffle_epi32(m, _MM_SHUFFLE(2, 2, 0, 0));
      const __m128i inf_high = _mm_set1_epi32(0x7ff00000);
      const __m128i low_zero = _mm_cmpeq_epi32(low, _mm_setzero_si128());
      above = _mm_or_si128(_mm_cmpgt_epi32(high, inf_high),
                           _mm_andnot_si128(low_zero, _mm_cmpeq_epi32(high, inf_high)));
    }
    return typename B::batch_bool_type(static_cast<typename B::register_type>(xsimd::bitwise_cast<B>(above)));
  }
}

// Per lane: x's sign bit set (-0 included) ? if_set : if_clear.
template <class T, class A>
GIMBAL_KERNEL_INLINE batch<T, A> where_negative(batch<T, A> x, batch<T, A> if_set, batch<T, A> if_clear) noexcept {
  if constexpr (is_avx512<A>) {
    using I = batch<int_for<T>, A>;
    const I bits = xsimd::bitwise_cast<I>(x), sign(std::numeric_limits<int_for<T>>::min());
    if constexpr (std::is_same_v<T, float>) return detail_avx512::blend<T, A>(_mm512_test_epi32_mask(bits, sign), if_set, if_clear);
    else return detail_avx512::blend<T, A>(_mm512_test_epi64_mask(bits, sign), if_set, if_clear);
  } else {
    return select_by_sign<T, A>(x, if_set, if_clear);
  }
}

}  // namespace detail_atan2

// atan2(y, x) per lane, as C99 Annex F / std::atan2 for every input (see the top of this file).
// Call it qualified, kernels::atan2<T, A>(y, x): unqualified, argument-dependent lookup also finds
// xsimd::atan2 and the call is ambiguous.
// Domain: what the caller guarantees about (y, x), for less work with the same bits.
// - any: nothing (the public atan2).
// - finite: finite y and x (the decompositions, whose inputs are checked first). No NaN lanes to
//   find, and step 2's guard only replaces a zero d by 1 (0 / 1 = 0 where both are zero; on
//   AVX-512 one vfixupimm, no mask; not max(d, smallest subnormal), whose subnormal divisor cost
//   2.5x the whole decomposition on this Zen 5 where a pair is (0, 0), as at exact lock). n == d
//   != 0 is then t == 1 exactly (below 1, n <= d - ulp(d) puts n / d at most 1 - 2^-24 resp.
//   2^-53, a number of T, so correct rounding keeps it below). k pi/2 is selected, not multiplied.
// - finite_x_nonnegative, finite_y_nonnegative: also x, resp. y, is +0 or positive (sign bit
//   clear): the branches for the other sign drop out.
enum class atan2_domain { any, finite, finite_x_nonnegative, finite_y_nonnegative };

template <class T, class A, atan2_domain Domain = atan2_domain::any>
GIMBAL_KERNEL_INLINE batch<T, A> atan2(batch<T, A> y, batch<T, A> x) noexcept {
  using B = batch<T, A>;
  using K = atan2_constants<T>;
  const B sign_bit(T(-0.0));
  const B zero(T(0)), one(T(1));
  if constexpr (Domain != atan2_domain::any) {
    constexpr bool x_nonnegative = Domain == atan2_domain::finite_x_nonnegative;
    constexpr bool y_nonnegative = Domain == atan2_domain::finite_y_nonnegative;
    // x's sign bit set ? if_set : if_clear.
    auto by_x_sign = [&](B if_set, B if_clear) GIMBAL_LAMBDA_INLINE {
      if constexpr (x_nonnegative) return if_clear;
      else return detail_atan2::where_negative<T, A>(x, if_set, if_clear);
    };
    const B ax = x_nonnegative ? x : xsimd::abs(x), ay = y_nonnegative ? y : xsimd::abs(y);
    const auto swap = ay > ax;
    const B d = xsimd::max(ax, ay);
    B divisor;
    if constexpr (is_avx512<A>) {
      // Token response table: class 2 (+-0) -> response 0xA (+1.0); every other class -> 0 (d).
      using I = batch<int_for<T>, A>;
      if constexpr (std::is_same_v<T, float>) divisor = _mm512_fixupimm_ps(d, d, I(0xA00), 0);
      else divisor = _mm512_fixupimm_pd(d, d, I(0xA00), 0);
    } else {
      divisor = xsimd::select(d == zero, one, d);
    }
    const B t = xsimd::min(ax, ay) / divisor;
    const B z = t * t;
    const B q = horner<T, A>(z, K::poly) * z;
    // k pi/2 as hi + lo for k = swap ? 1 : (x negative ? 2 : 0): the products k * part, zeros'
    // signs included (0 * lo is -0 where lo < 0).
    const B hi = xsimd::select(swap, B(K::half_pi_hi), by_x_sign(B(2 * K::half_pi_hi), B(0 * K::half_pi_hi)));
    const B lo = xsimd::select(swap, B(K::half_pi_lo), by_x_sign(B(2 * K::half_pi_lo), B(0 * K::half_pi_lo)));
    const B st = x_nonnegative ? t ^ xsimd::select(swap, sign_bit, zero)
                               : t ^ ((x & sign_bit) ^ xsimd::select(swap, sign_bit, zero));
    const B sum = hi + st;
    const B err = (hi - sum) + st;
    B r = sum + fmadd(st, q, err + lo);
    r = xsimd::select(t == one, by_x_sign(B(K::three_quarter_pi), B(K::quarter_pi)), r);
    return y_nonnegative ? r : r | (y & sign_bit);
  }
  const auto nan = detail_atan2::nan_lanes<T, A>(x) || detail_atan2::nan_lanes<T, A>(y);
  const B ax = xsimd::select(nan, zero, xsimd::abs(x));  // no NaN beyond this point
  const B ay = xsimd::select(nan, zero, xsimd::abs(y));
  const auto swap = ay > ax;
  const B n = xsimd::select(swap, ax, ay), d = xsimd::select(swap, ay, ax);
  const auto equal = n == d;
  const B t = xsimd::select(equal, zero, n) / xsimd::select(equal, one, d);

  const B z = t * t;
  const B q = horner<T, A>(z, K::poly) * z;

  // k = swap ? 1 : (x negative ? 2 : 0), and s's sign: negative iff swap != (x negative).
  const B k = xsimd::select(swap, one, detail_atan2::where_negative<T, A>(x, B(T(2)), zero));
  const B st = t ^ ((x & sign_bit) ^ xsimd::select(swap, sign_bit, zero));
  const B hi = k * B(K::half_pi_hi), lo = k * B(K::half_pi_lo);  // exact: k is 0, 1 or 2
  const B sum = hi + st;
  const B err = (hi - sum) + st;  // Fast2Sum: |hi| >= t or hi = 0
  B r = sum + fmadd(st, q, err + lo);

  const auto quarter = equal && (d > zero);
  r = xsimd::select(quarter, detail_atan2::where_negative<T, A>(x, B(K::three_quarter_pi), B(K::quarter_pi)), r);
  r = r | (y & sign_bit);  // r >= +0 here
  return xsimd::select(nan, B(std::numeric_limits<T>::quiet_NaN()), r);
}

}  // namespace gimbal::kernels
