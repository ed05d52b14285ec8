// Kernel: quaternions -> Euler angles of one intrinsic sequence, with the gimbal-lock flags
// (Bernardes & Viollet, PLoS ONE 17(11): e0276302, 2022).
//
// With P, e and Rcanon as in quaternion.hpp, the canonical quaternion is (w, e p, e r, e s), where
// p, r, s are q's components along the sequence's axes i, j, k'. In half angles:
//   proper Euler (Rx Ry Rx):  (w, p) = cos(b/2) (cos, sin)((a + c)/2),
//                             (r, e s) = sin(b/2) (cos, sin)((a - c)/2);
//   Tait-Bryan (Rx Ry Rz):    (w + e r, p + s) = sqrt2 sin(b/2 + pi/4) (cos, sin)((a + c)/2),
//                             (w - e r, p - s) = sqrt2 cos(b/2 + pi/4) (cos, sin)((a - c)/2)
// (the Tait-Bryan rows are Bernardes & Viollet's rotation of the quaternion, derived for this
// canonical product; e's sign goes into the angles as atan2(-y, x) = -atan2(y, x)). So the half
// sum and half difference are two atan2, and the middle angle is 2 atan2 of the two pairs' lengths:
// every angle from a ratio of components, none from an asin.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>

#include "atan2.hpp"
#include "quaternion.hpp"
#include "simd.hpp"
#include "table.hpp"

namespace gimbal::kernels {

using detail::decompose_params;  // table.hpp

template <class T>
struct angle_constants;
template <>
struct angle_constants<float> {
  static constexpr float pi_hi = 3.14159274101257324f, pi_lo = -8.74227765734758577e-8f;
};
template <>
struct angle_constants<double> {
  static constexpr double pi_hi = 3.14159265358979311600, pi_lo = 1.22464679914735317723e-16;
};

// x in [-2 pi, 2 pi] to [-pi, pi] (T's pi): one subtraction of 2 pi in two parts, with x's sign,
// where |x| > pi.
template <class T, class A>
GIMBAL_KERNEL_INLINE batch<T, A> wrap_pi(batch<T, A> x) noexcept {
  using B = batch<T, A>;
  using K = angle_constants<T>;
  const B sign = x & B(T(-0.0));
  return xsimd::select(xsimd::abs(x) > B(K::pi_hi), (x - (B(2 * K::pi_hi) ^ sign)) - (B(2 * K::pi_lo) ^ sign), x);
}

// decompose_params as the batch loop uses them, resolved once per chunk: read inside the loop they
// would be reloaded after every store of a lock byte (a char may alias them).
template <class T, class A>
struct angle_params {
  batch<T, A> tan2_half_threshold;  // tan(threshold / 2)^2, rounded to T
  batch<T, A> tolerance;            // rotation_tolerance, rounded to T
  batch<T, A> norm2_low, norm2_high;  // unit_norm's window (quaternion.hpp)
  int policy;
  explicit angle_params(const decompose_params& p) noexcept
      : tan2_half_threshold(static_cast<T>(p.tan_half_threshold * p.tan_half_threshold)),
        tolerance(static_cast<T>(p.tolerance)),
        norm2_low(unit_norm2_low<T>(p.tolerance)),
        norm2_high(unit_norm2_high<T>(p.tolerance)),
        policy(p.policy) {}
};

// Angles (out[0..2]) and lock code (1 in lock, else 0) of the quaternion (x, y, z, w) for
// intrinsic sequence Seq. The quaternion must be finite and canonical, of any length: every angle
// comes from atan2 of two of its (combined) components and the lock test compares two squared
// lengths, so its scale cancels.
// The middle angle from one atan2 of the pairs' squared lengths S = |sum|^2, D = |diff|^2. With
// theta = atan2(sqrt S, sqrt D), the paper's angles are b = 2 atan2(sqrt D, sqrt S) = pi - 2 theta
// (proper Euler) and b = +-(2 theta - pi/2) (Tait-Bryan), and sin 2 theta = 2 sqrt(S D) / (S + D),
// cos 2 theta = (D - S) / (S + D): so proper Euler b = atan2(2 sqrt(S D), S - D) and Tait-Bryan
// b = +-atan2(S - D, 2 sqrt(S D)), where S - D = 4 (w r_e + p s) exactly, computed so without the
// cancellation of S - D. One square root, and 2 sqrt(S D) is exactly 0 at lock.
template <class T, class A, class Seq>
GIMBAL_KERNEL_INLINE batch<T, A> angles_from_canonical(batch<T, A> x, batch<T, A> y, batch<T, A> z, batch<T, A> w,
                                                       const angle_params<T, A>& params, batch<T, A> (&out)[3]) noexcept {
  using B = batch<T, A>;
  const B zero(T(0)), one(T(1)), two(T(2));
  const B v[3] = {x, y, z};
  const B p = v[Seq::axis_of[0]], r = v[Seq::axis_of[1]], s = v[Seq::axis_of[2]];
  const B r_e = Seq::odd ? negate<T, A>(r) : r, s_e = Seq::odd ? negate<T, A>(s) : s;

  B sum_x, sum_y, diff_x, diff_y;
  if constexpr (Seq::proper) {
    sum_x = w, sum_y = p, diff_x = r, diff_y = s_e;
  } else {
    sum_x = w + r_e, sum_y = p + s, diff_x = w - r_e, diff_y = p - s;
  }
  constexpr atan2_domain finite = atan2_domain::finite;
  const B half_sum = kernels::atan2<T, A, finite>(sum_y, sum_x), half_diff = kernels::atan2<T, A, finite>(diff_y, diff_x);
  // The pairs' squared lengths: |components| <= 4 keeps them finite.
  const B sum2 = fmadd(sum_x, sum_x, sum_y * sum_y), diff2 = fmadd(diff_x, diff_x, diff_y * diff_y);
  const B cross = two * xsimd::sqrt(sum2 * diff2);
  B middle;
  if constexpr (Seq::proper) {
    middle = kernels::atan2<T, A, atan2_domain::finite_y_nonnegative>(cross, sum2 - diff2);
  } else {
    middle = kernels::atan2<T, A, atan2_domain::finite_x_nonnegative>(B(T(4)) * fmadd(w, r_e, p * s), cross);
    if constexpr (Seq::odd) middle = negate<T, A>(middle);
  }

  // In lock when the distance to the singular value, 2 atan2(min, max) of the lengths, is at most
  // the threshold: min^2 <= tan(threshold / 2)^2 max^2, without another atan2.
  const B shorter = xsimd::min(sum2, diff2), longer = xsimd::max(sum2, diff2);
  const auto locked = shorter <= params.tan2_half_threshold * longer;
  const auto sum_known = diff2 <= sum2;  // (a + c)/2 determined, (a - c)/2 free
  B first = half_sum + half_diff, third = half_sum - half_diff;
  if (params.policy == 0) {  // zero_third
    first = xsimd::select(locked, two * xsimd::select(sum_known, half_sum, half_diff), first);
    third = xsimd::select(locked, zero, third);
  } else if (params.policy == 1) {  // zero_first
    third = xsimd::select(locked, two * xsimd::select(sum_known, half_sum, negate<T, A>(half_diff)), third);
    first = xsimd::select(locked, zero, first);
  }
  out[0] = wrap_pi<T, A>(first);
  out[1] = middle;
  out[2] = wrap_pi<T, A>(third);
  return xsimd::select(locked, one, zero);
}

// Angles (out[0..2]) and flags of the quaternion q = (x, y, z, w) for intrinsic sequence Seq.
template <class T, class A, class Seq>
GIMBAL_KERNEL_INLINE flags_batch<T, A> euler_from_quat(const batch<T, A> (&q)[4], const angle_params<T, A>& params,
                                                       batch<T, A> (&out)[3]) noexcept {
  using B = batch<T, A>;
  const B zero(T(0)), one(T(1));
  const auto ok = bounded<T, A>(q[0]) && bounded<T, A>(q[1]) && bounded<T, A>(q[2]) && bounded<T, A>(q[3]);
  B x = xsimd::select(ok, q[0], zero), y = xsimd::select(ok, q[1], zero), z = xsimd::select(ok, q[2], zero),
    w = xsimd::select(ok, q[3], one);
  const B norm2 = fmadd(x, x, fmadd(y, y, fmadd(z, z, w * w)));
  const auto valid = ok && norm2 >= params.norm2_low && norm2 <= params.norm2_high;
  // q and -q give the same bits (also for angles of exactly +-pi).
  canonical_sign<T, A>(x, y, z, w);
  const B lock = angles_from_canonical<T, A, Seq>(x, y, z, w, params, out);
  const B nan(std::numeric_limits<T>::quiet_NaN());
  for (auto& angle : out) angle = xsimd::select(valid, angle, nan);
  return xsimd::select(valid, lock, B(T(2)));
}

// One chunk: in = {x, y, z, w}, out = {a, b, c} (the intrinsic sequence's order), lock may be null.
template <class T, class A, class Seq>
void quat_to_euler(const T* const* in, T* const* out, std::uint8_t* lock, std::size_t n,
                   const decompose_params& params) noexcept {
  using B = batch<T, A>;
  const angle_params<T, A> resolved(params);
  for_each_batch<T, A, 4, 3>(in, out, lock, n, [&resolved](const B(&q)[4], B(&angles)[3]) GIMBAL_LAMBDA_INLINE {
    return euler_from_quat<T, A, Seq>(q, resolved, angles);
  });
}

// One chunk: in = the 9 matrix planes, out = {a, b, c} (the intrinsic sequence's order), lock may
// be null. Shepperd's vector is decomposed as it is (its length and sign cancel, see
// angles_from_canonical): no normalisation, no quaternion checks. In two passes over blocks that
// stay in L1: the matrices to Shepperd's vectors (canonical sign) and a validity plane, then those
// to angles. One pass of the same arithmetic kept too many values live and spilled (17% slower,
// measured on AVX-512 float in cache with a microbenchmark of the kernel alone). Every lane goes
// through the same two steps whatever its block or position, so its bits depend on it alone.
// Blocks of 8 batches (128 elements in AVX-512 float, 512 bytes per plane): from memory the first
// pass reads the nine planes in short bursts between the second pass's arithmetic, which the
// hardware prefetchers keep up with. Measured 2026-12-20 on AVX-512 float, N = 10^7, the kernel
// alone with 15 interleaved repetitions of each block size: 8 batches ran 1.39x as fast as 32 on
// one core (513 against 370 M/s) and 1.42x on two (1006 against 710); in cache (N = 32768) 5%
// slower (558 against 585). 4 and 16 batches were between; AVX2 (compute-bound) did not care;
// AVX-512 double: 1.22x on one core, 1.21x on two at 10^7, 3% slower in cache. Software prefetch
// of the next blocks (1, 2 or 4 ahead) was 20-35% slower, and non-temporal stores of the angles
// 10% slower at 10^7, the same hour.
template <class T, class A, class Seq>
void matrix_to_euler(const T* const* in, T* const* out, std::uint8_t* lock, std::size_t n,
                     const decompose_params& params) noexcept {
  using B = batch<T, A>;
  constexpr std::size_t block = 8 * B::size;
  const angle_params<T, A> resolved(params);
  alignas(64) T vectors[5][block];
  T* const stage[5] = {vectors[0], vectors[1], vectors[2], vectors[3], vectors[4]};
  const T* const staged[5] = {vectors[0], vectors[1], vectors[2], vectors[3], vectors[4]};
  for (std::size_t at = 0; at < n; at += block) {
    const std::size_t count = n - at < block ? n - at : block;
    const T* src[9];
    for (int e = 0; e < 9; ++e) src[e] = in[e] + at;
    for_each_batch<T, A, 9, 5, 2>(src, stage, nullptr, count, [&resolved](const B(&m)[9], B(&v)[5]) GIMBAL_LAMBDA_INLINE {
      B q[4];
      const auto valid = shepperd_vector<T, A>(m, resolved.tolerance, q);
      canonical_sign<T, A>(q[0], q[1], q[2], q[3]);
      for (int k = 0; k < 4; ++k) v[k] = q[k];
      v[4] = xsimd::select(valid, B(T(1)), B(T(0)));
      return flags_batch<T, A>(T(0));
    });
    T* dst[3] = {out[0] + at, out[1] + at, out[2] + at};
    for_each_batch<T, A, 5, 3, 2>(staged, dst, lock ? lock + at : nullptr, count,
                               [&resolved](const B(&v)[5], B(&angles)[3]) GIMBAL_LAMBDA_INLINE {
      const auto valid = v[4] != B(T(0));
      const B flag = angles_from_canonical<T, A, Seq>(v[0], v[1], v[2], v[3], resolved, angles);
      const B nan(std::numeric_limits<T>::quiet_NaN());
      for (auto& angle : angles) angle = xsimd::select(valid, angle, nan);
      return xsimd::select(valid, flag, B(T(2)));
    });
  }
}

}  // namespace gimbal::kernels
