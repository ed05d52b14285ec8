// Lane-independent sine and cosine of a batch, in float and double.
//
// Why not xsimd::sincos: it picks one range reduction for the whole batch (a lane's result depends
// on its neighbours, and one large lane slows them all) and its scalar tail calls libm, so results
// would change with batch width and chunking. Here every lane's result depends only on its own value:
//  1. k = nearest integer to x * 2/pi (the magic-number trick: the low mantissa bits of
//     x*2/pi + 1.5*2^p hold k, so the quadrant comes out with integer operations);
//  2. r = x - k*pi/2 with a Cody-Waite split of pi/2, valid while |x| <= fast_limit: 3 parts with
//     FMA; 4 without, the first three with trailing zero bits so that k*part is exact, and the
//     subtractions' rounding errors carried in a tail, so that r is rounded once either way;
//  3. lanes with |x| > fast_limit (rare) are reduced exactly, one by one, by reduce_half_pi
//     (Payne-Hanek), and rejoin the batch: they cost their own reduction and nothing else;
//  4. minimax polynomials on |r| <= pi/4 (Cephes' for float, fdlibm's kernel_sin/kernel_cos for
//     double), then swap and negate by the quadrant's two low bits.
// NaN and +-Inf give NaN for both. No floating-point exception is relied on, and none but inexact
// (and underflow, for tiny results) is raised: large lanes, Inf included, never reach the fast
// path's arithmetic (they are zeroed there and replaced by their exact reduction).
// Accuracy is measured by tests/accuracy/sincos_float_exhaustive.cpp (every float) and
// sincos_double_mpfr.cpp; include/gimbal/trig.hpp states the figures.
#pragma once

#include "../trig_reduce.hpp"
#include "simd.hpp"

namespace gimbal::kernels {

namespace trig {
#include "../trig_constants.inc"
}  // namespace trig

template <class T>
struct sincos_constants;

template <>
struct sincos_constants<float> {
  static constexpr float two_over_pi = trig::two_over_pi_f;
  static constexpr float magic = 0x1.8p23f;  // 1.5 * 2^23: adding it rounds to an integer
  static constexpr float fast_limit = 8192.0f;  // |k| <= 5216 < 2^13, see half_pi_f
  static constexpr const float* half_pi = trig::half_pi_f;
  static constexpr const float* half_pi_fma = trig::half_pi_fma_f;
  // sin(r) = r + r^3 * (s0 + s1 z + s2 z^2), cos(r) = 1 + z (c0 + c1 z + c2 z^2 + c3 z^3), z = r^2
  static constexpr float sin_poly[] = {-1.6666654611e-1f, 8.3321608736e-3f, -1.9515295891e-4f};
  static constexpr float cos_poly[] = {-0.5f, 4.166664568298827e-2f, -1.388731625493765e-3f, 2.443315711809948e-5f};
  // For callers that need an absolute bound only (AbsoluteOnly): cos(r) = 1 + z (c0 + c1 z + c2 z^2),
  // one multiply-add less. A minimax fit of cos(r) - 1 on |r| <= pi/4 (weighted least squares,
  // Lawson iterations): 3.2e-8 with exact coefficients; evaluated in float over every float in
  // [0, pi/4 * 1.001] (a brute-force sweep), 8.9e-8 absolute against 5.2e-8 for cos_poly.
  // tests/test_matrix.cpp (MatrixCosine) holds the kernels' cosine to 1.5e-7 on every target.
  static constexpr float cos_poly_short[] = {-0.49999894782411125f, 0.04165629463137882f, -0.001359782371661952f};
};

template <>
struct sincos_constants<double> {
  static constexpr double two_over_pi = trig::two_over_pi_d;
  static constexpr double magic = 0x1.8p52;
  static constexpr double fast_limit = 1048576.0;  // |k| <= 667544 < 2^20, see half_pi_d
  static constexpr const double* half_pi = trig::half_pi_d;
  static constexpr const double* half_pi_fma = trig::half_pi_fma_d;
  static constexpr double sin_poly[] = {-1.66666666666666324348e-01, 8.33333333332248946124e-03,
                                        -1.98412698298579493134e-04, 2.75573137070700676789e-06,
                                        -2.50507602534068634195e-08, 1.58969099521155010221e-10};
  static constexpr double cos_poly[] = {-0.5, 4.16666666666666019037e-02,  -1.38888888888741095749e-03,
                                        2.48015872894767294178e-05,  -2.75573143513906633035e-07,
                                        2.08757232129817482790e-09, -1.13596475577881948265e-11};
};

// Horner's scheme over a constant coefficient array, lowest degree first.
template <class T, class A, std::size_t N>
inline batch<T, A> horner(batch<T, A> z, const T (&coef)[N]) noexcept {
  batch<T, A> acc(coef[N - 1]);
  for (std::size_t i = N - 1; i-- > 0;) acc = fmadd(acc, z, batch<T, A>(coef[i]));
  return acc;
}

// The out-of-line part of sincos: replaces r and the quadrant of every lane outside the fast range
// (the same mask the caller branched on, so a lane's path never depends on how it is recomputed)
// by the exact reduction. Kept out of the hot loop.
template <class T, class A, class Mask>
[[gnu::noinline, gnu::cold]] void reduce_large_lanes(batch<T, A> x, Mask fast, batch<T, A>& r,
                                                     batch<int_for<T>, A>& quadrant) noexcept {
  constexpr std::size_t W = batch<T, A>::size;
  alignas(64) T xs[W], rs[W];
  alignas(64) int_for<T> qs[W], fs[W];
  x.store_aligned(xs);
  r.store_aligned(rs);
  quadrant.store_aligned(qs);
  xsimd::bitwise_cast<batch<int_for<T>, A>>(xsimd::select(fast, batch<T, A>(T(-0.0)), batch<T, A>(T(0))))
      .store_aligned(fs);
  for (std::size_t i = 0; i < W; ++i) {
    if (fs[i] == 0) {  // huge, +-Inf and NaN (which gets a NaN r)
      const detail::reduced_angle red = detail::reduce_half_pi(static_cast<double>(xs[i]));
      rs[i] = static_cast<T>(red.r);
      qs[i] = red.quadrant;
    }
  }
  r = batch<T, A>::load_aligned(rs);
  quadrant = batch<int_for<T>, A>::load_aligned(qs);
}

// True for lanes the fast path handles: |x| <= fast_limit (false for NaN and +-Inf too).
template <class T, class A>
inline auto in_fast_range(batch<T, A> x) noexcept {
  return quiet_abs_le<T, A>(x, sincos_constants<T>::fast_limit);
}

// The fast window: lanes with k = round(x * 2/pi) in [-2^(bits-1), 2^(bits-1)), which the matrix
// kernel's hot loop tests on the bits of x * 2/pi + magic (see flag_outside_window). It lies inside
// in_fast_range (|k| <= 2^(bits-1) + 2 means |x| < 6440 or 823560), so a lane inside it takes the
// fast path whether its batch is checked lane by lane (sincos, compose_matrix) or as a whole.
template <class T>
struct fast_window {
  static constexpr int bits = sizeof(T) == 4 ? 13 : 20;
  // Added to the magic constant so that k + offset is in [0, 2^bits) exactly inside the window. A
  // multiple of 4, so the quadrant bits are unchanged; small against the magic, whose binade (unit
  // in the last place 1) the sum stays in, so k and its rounding are unchanged too.
  static constexpr T offset = T(std::int64_t{1} << (bits - 1));
};

// Step 1: x * 2/pi + magic, rounded: its low mantissa bits hold k + fast_window offset (the
// magic-number trick: the sum's unit in the last place is 1). NegateSin: the quadrant is offset by
// 2 (x + pi), which sincos_from_reduced<NegateSin> turns into -sin(x) and cos(x) at no cost.
template <class T, bool NegateSin>
inline constexpr T shift_magic = sincos_constants<T>::magic + fast_window<T>::offset + (NegateSin ? T(2) : T(0));

template <class T, class A, bool NegateSin = false>
GIMBAL_KERNEL_INLINE batch<T, A> shift_fast(batch<T, A> x) noexcept {
  using B = batch<T, A>;
  return fmadd(x, B(sincos_constants<T>::two_over_pi), B(shift_magic<T, NegateSin>));
}

// d = x - y rounded and its rounding error e = (x - y) - d, exactly (Dekker's Fast2Sum on x and -y),
// provided |x| >= |y| or x is a multiple of ulp(y). The second case, which the reduction below
// relies on where the subtraction cancels: with |x| < |y|, x - y is a multiple of ulp(y), so is
// d's rounding error (d is exact or on a coarser grid) and it is at most ulp(y); so d - x is a
// multiple of ulp(y) of magnitude at most |y| + ulp(y), representable, and so is e.
template <class T, class A>
GIMBAL_KERNEL_INLINE void fast_two_diff(batch<T, A> x, batch<T, A> y, batch<T, A>& d, batch<T, A>& e) noexcept {
  d = x - y;
  e = (x - d) - y;
}

// Step 2: r = x - k*pi/2 and the quadrant (in the low bits of an integer batch), valid where
// in_fast_range, from x and shift_fast<NegateSin>(x).
// With a real FMA, x - k*g0 is exact for g0 = pi/2 rounded to T, and 3 parts suffice; without,
// the 4-part split has trailing zeros so that each k*part is exact, and the rounding errors of the
// subtractions go into a tail (fast_two_diff), so r is rounded once.
// AbsoluteOnly: callers that need an absolute error bound only (the matrix kernels: 1e-6 in float,
// 1e-14 in double) drop the third part on FMA targets and the tail on SSE2. On FMA targets r then
// errs by at most |k| * 2^-49 in float and |k| * 2^-109 in double (< 1e-11 and < 1.1e-27 for |x| <=
// fast_limit): far below the results' resolution, but not a small relative error when r itself is
// tiny. On SSE2 r is within about an ulp of r.
template <class T, class A, bool NegateSin = false, bool AbsoluteOnly = false>
GIMBAL_KERNEL_INLINE void reduce_shifted(batch<T, A> x, batch<T, A> shifted, batch<T, A>& r,
                                         batch<int_for<T>, A>& quadrant) noexcept {
  using B = batch<T, A>;
  using K = sincos_constants<T>;
  const B k = shifted - B(shift_magic<T, NegateSin>);
  if constexpr (has_native_fma<A>) {
    r = fnmadd(k, B(K::half_pi_fma[0]), x);
    r = fnmadd(k, B(K::half_pi_fma[1]), r);
    if constexpr (!AbsoluteOnly) r = fnmadd(k, B(K::half_pi_fma[2]), r);
  } else if constexpr (AbsoluteOnly) {
    r = fnmadd(k, B(K::half_pi[0]), x);
    r = fnmadd(k, B(K::half_pi[1]), r);
    r = fnmadd(k, B(K::half_pi[2]), r);
    r = fnmadd(k, B(K::half_pi[3]), r);
  } else {
    // Subtracting k*part1 and k*part2 each rounds; left alone, the two roundings give r an error of
    // up to an ulp of r, and sse2 reached 2.46 ulp where sin or cos falls a binade below r. Their
    // errors, taken exactly by fast_two_diff, join k*part3 in a tail added once: r is rounded
    // once, as on the FMA targets. fast_two_diff is exact here: r0 lies on the grid of ulp(x) or
    // of part0's lowest bit, r1 on that grid or part1's lowest bit, and |k*part1| < |x| / 2^10,
    // |k*part2| < |x| / 2^23, so each grid is at least as coarse as the ulp of what is subtracted.
    const B r0 = fnmadd(k, B(K::half_pi[0]), x);  // exact: k*part0 is, and x is close to it
    B r1, e1, r2, e2;
    fast_two_diff<T, A>(r0, k * B(K::half_pi[1]), r1, e1);  // k*part1, k*part2: exact products
    fast_two_diff<T, A>(r1, k * B(K::half_pi[2]), r2, e2);
    r = r2 + fnmadd(k, B(K::half_pi[3]), e1 + e2);
  }
  quadrant = xsimd::bitwise_cast<batch<int_for<T>, A>>(shifted);
}

// Steps 1-2.
template <class T, class A, bool NegateSin = false, bool AbsoluteOnly = false>
GIMBAL_KERNEL_INLINE void reduce_fast(batch<T, A> x, batch<T, A>& r, batch<int_for<T>, A>& quadrant) noexcept {
  reduce_shifted<T, A, NegateSin, AbsoluteOnly>(x, shift_fast<T, A, NegateSin>(x), r, quadrant);
}

// For the unchecked path (AVX-512 only): x with |x| > fast_limit (+-Inf included) replaced by
// +-fast_limit, NaN kept, in one vrangep (the smaller magnitude, with x's sign), which raises no
// exception for a quiet NaN (SSE's and AVX's min and max do: they would need a compare and a blend
// more). The result is finite or a quiet NaN, so the fast path's arithmetic on it raises no
// floating-point exception; lanes it changed (and NaN lanes) fall outside the fast window. Lanes
// with |x| <= fast_limit keep their bits.
template <class T, class A>
GIMBAL_KERNEL_INLINE batch<T, A> clamp_to_fast_range(batch<T, A> x) noexcept {
  static_assert(is_avx512<A>);
  using B = batch<T, A>;
  constexpr T limit = sincos_constants<T>::fast_limit;
  if constexpr (std::is_same_v<T, float>) return _mm512_range_ps(x, B(limit), 0x6);
  else return _mm512_range_pd(x, B(limit), 0x6);
}

// flags |= the bit patterns of shift_fast(x) for a batch's three angles (a vpternlog and a vpor);
// after a block, all_inside_window(flags) tells whether every lane of the block was inside the fast
// window. An OR of the patterns suffices because the angles went through clamp_to_fast_range
// first: |x| <= fast_limit puts shift_fast(x) in (magic - 2^bits, magic + 2^(bits+1)) (float:
// magic - 1121 to magic + 9314). Inside the window a pattern is the magic's bits plus some of the
// low `bits` bits, and an OR of such patterns keeps that form. Above the window a lane sets bit
// `bits`, which no pattern of the window has; below it (magic - d, 0 < d < 2^bits) it sets every
// bit from `bits` to the one under the magic's top mantissa bit; a NaN sets exponent bits the
// magic lacks. Each of those survives the OR and fails the test.
template <class T, class A>
GIMBAL_KERNEL_INLINE void flag_outside_window(batch<int_for<T>, A>& flags, batch<T, A> ta, batch<T, A> tb,
                                              batch<T, A> tc) noexcept {
  static_assert(is_avx512<A>);
  using I = batch<int_for<T>, A>;
  flags = _mm512_ternarylogic_epi32(flags, xsimd::bitwise_cast<I>(ta), xsimd::bitwise_cast<I>(tb), 0xfe);  // a | b | c
  flags = flags | xsimd::bitwise_cast<I>(tc);
}

template <class T, class A>
GIMBAL_KERNEL_INLINE bool all_inside_window(batch<int_for<T>, A> flags) noexcept {
  using I = batch<int_for<T>, A>;
  const I high(~((int_for<T>{1} << fast_window<T>::bits) - 1));
  return xsimd::all((flags & high) == I(std::bit_cast<int_for<T>>(sincos_constants<T>::magic)));
}

namespace detail_avx512 {
// Lanes whose integer has bit 0 set, as a mask register.
template <class T, class A>
GIMBAL_KERNEL_INLINE auto low_bit_set(batch<int_for<T>, A> q) noexcept {
  if constexpr (std::is_same_v<T, float>) return _mm512_test_epi32_mask(q, batch<int_for<T>, A>(1));
  else return _mm512_test_epi64_mask(q, batch<int_for<T>, A>(1));
}
// m ? x : y per lane.
template <class T, class A, class Mask>
GIMBAL_KERNEL_INLINE batch<T, A> blend(Mask m, batch<T, A> x, batch<T, A> y) noexcept {
  if constexpr (std::is_same_v<T, float>) return _mm512_mask_blend_ps(m, y, x);
  else return _mm512_mask_blend_pd(m, y, x);
}
// m ? x ^ bits : y per lane (one masked xor).
template <class T, class A, class Mask>
GIMBAL_KERNEL_INLINE batch<T, A> xor_where(Mask m, batch<T, A> x, batch<T, A> bits, batch<T, A> y) noexcept {
  if constexpr (std::is_same_v<T, float>) return _mm512_mask_xor_ps(y, m, x, bits);
  else return _mm512_mask_xor_pd(y, m, x, bits);
}
// x ^ (from & mask), or with Invert x ^ (~from & mask): one vpternlog.
template <class T, class A, bool Invert>
GIMBAL_KERNEL_INLINE batch<T, A> xor_sign_from(batch<T, A> x, batch<T, A> from, batch<T, A> mask) noexcept {
  using I = batch<int_for<T>, A>;
  constexpr int table = Invert ? 0xd2 : 0x78;  // a ^ (~b & c), a ^ (b & c) for a = 0xf0, b = 0xcc, c = 0xaa
  return xsimd::bitwise_cast<batch<T, A>>(I(_mm512_ternarylogic_epi32(
      xsimd::bitwise_cast<I>(x), xsimd::bitwise_cast<I>(from), xsimd::bitwise_cast<I>(mask), table)));
}
}  // namespace detail_avx512

// Step 4: sine and cosine of x = quadrant * pi/2 + r (with NegateSin, of the x whose quadrant was
// offset by 2 in reduce_fast: -sin(x) and cos(x)). AbsoluteOnly (float): the shorter cosine
// polynomial, cos_poly_short.
template <class T, class A, bool NegateSin = false, bool AbsoluteOnly = false>
GIMBAL_KERNEL_INLINE void sincos_from_reduced(batch<T, A> r, batch<int_for<T>, A> quadrant, batch<T, A>& sin_out,
                                batch<T, A>& cos_out) noexcept {
  using B = batch<T, A>;
  using I = batch<int_for<T>, A>;
  using K = sincos_constants<T>;
  constexpr int bits = static_cast<int>(sizeof(T) * 8);
  const B z = r * r;
  const B s = fmadd(r * z, horner<T, A>(z, K::sin_poly), r);
  B c;
  if constexpr (AbsoluteOnly && std::is_same_v<T, float>) c = fmadd(horner<T, A>(z, K::cos_poly_short), z, B(T(1)));
  else c = fmadd(horner<T, A>(z, K::cos_poly), z, B(T(1)));
  const B sign_mask(T(-0.0));
  if constexpr (is_avx512<A>) {
    // The same values in 6 instructions instead of 9, with mask registers: a test of bit 0 gives
    // the odd lanes; the cosine's sign for quadrant q is bit 1 of q + 1, which equals bit 1 of q
    // with the odd lanes flipped, and the flip goes into the select (odd ? -s : c, one masked
    // xor). NegateSin (quadrant offset by 2) inverts that bit for the cosine: the ternary logic's
    // other table (a ^ (~b & c) instead of a ^ (b & c)).
    using namespace detail_avx512;
    const auto odd = low_bit_set<T, A>(quadrant);
    const B bit1 = xsimd::bitwise_cast<B>(quadrant << (bits - 2));  // bit 1 of quadrant at the sign
    sin_out = xor_sign_from<T, A, false>(blend<T, A>(odd, c, s), bit1, sign_mask);
    cos_out = xor_sign_from<T, A, NegateSin>(xor_where<T, A>(odd, s, sign_mask, c), bit1, sign_mask);
  } else {
    // Odd quadrants swap sine and cosine (quadrant bit 0 moved to the sign bit selects); sin is
    // negated in quadrants 2, 3 and cos in 1, 2 (bit 1 of quadrant, resp. quadrant + 1).
    const B odd = xsimd::bitwise_cast<B>(quadrant << (bits - 1));
    const B sin_sign = xsimd::bitwise_cast<B>(quadrant << (bits - 2)) & sign_mask;
    // cos(x) = sin(x + pi/2); with NegateSin the quadrant already holds 2 more than x's, which
    // the sine wants (sin(x + pi) = -sin x) and the cosine must not (cos(x + pi) = -cos x).
    const B cos_sign = xsimd::bitwise_cast<B>((quadrant + I(NegateSin ? 3 : 1)) << (bits - 2)) & sign_mask;
    sin_out = select_by_sign(odd, c, s) ^ sin_sign;
    cos_out = select_by_sign(odd, s, c) ^ cos_sign;
  }
}

// The whole sincos for any input: the fast path, plus the exact reduction for the lanes outside it.
// AbsoluteOnly as in reduce_fast and sincos_from_reduced (callers that use it must use it on every
// path of a lane).
template <class T, class A, bool AbsoluteOnly = false>
inline void sincos(batch<T, A> x, batch<T, A>& sin_out, batch<T, A>& cos_out) noexcept {
  using B = batch<T, A>;
  B r;
  batch<int_for<T>, A> quadrant;
  const auto fast = in_fast_range<T, A>(x);
  if (xsimd::all(fast)) [[likely]] {
    reduce_fast<T, A, false, AbsoluteOnly>(x, r, quadrant);
  } else {
    // Lanes outside the range (huge, +-Inf, NaN) enter the fast path's arithmetic as 0, so that
    // Inf - Inf never raises FE_INVALID; then the exact reduction replaces them.
    reduce_fast<T, A, false, AbsoluteOnly>(xsimd::select(fast, x, B(T(0))), r, quadrant);
    reduce_large_lanes<T, A>(x, fast, r, quadrant);
  }
  sincos_from_reduced<T, A, false, AbsoluteOnly>(r, quadrant, sin_out, cos_out);
}

}  // namespace gimbal::kernels
