// Kernels: Euler angles -> quaternions, quaternions <-> rotation matrices; and the element-wise
// batch loop they (and decompose.hpp) share. Templates on the xsimd architecture, instantiated per
// target by make_table.hpp.
//
// Sequences as in euler_matrix.hpp: R_i(a) R_j(b) R_k(c) = P Rcanon(e a, e b, e c) P^T with P
// mapping x, y, z to the sequence's axes and e = det P. A quaternion (v, w) of M gives P M P^T the
// quaternion (e P v, w), so every sequence is the canonical product (Rx Ry Rz or Rx Ry Rx) with
// the sines' signs and the vector part's sign set by e, and its components scattered by P.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "euler_matrix.hpp"
#include "simd.hpp"
#include "sincos.hpp"

namespace gimbal::kernels {

// Per-lane status codes, as decompose.hpp's lock_flag (0 none, 1 gimbal lock, 2 not a rotation),
// held as T values.
template <class T, class A>
using flags_batch = batch<T, A>;

// Writes the low byte of each of the first `count` lanes of `flags` to out.
template <class T, class A>
GIMBAL_KERNEL_INLINE void store_flags(flags_batch<T, A> flags, std::uint8_t* out, std::size_t count) noexcept {
  constexpr std::size_t W = batch<T, A>::size;
  if constexpr (is_avx512<A>) {
    if (count == W) {
      if constexpr (std::is_same_v<T, float>)
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out), _mm512_cvtepi32_epi8(_mm512_cvttps_epi32(flags)));
      else _mm_storel_epi64(reinterpret_cast<__m128i*>(out), _mm512_cvtepi64_epi8(_mm512_cvttpd_epi64(flags)));
      return;
    }
  }
  alignas(64) T lanes[W];
  flags.store_aligned(lanes);
  for (std::size_t k = 0; k < count; ++k) out[k] = static_cast<std::uint8_t>(lanes[k]);
}

// The batch loop of an element-wise kernel: In input planes, Out output planes of n elements, and
// optionally a byte per element (flags_out, may be null). f(in, out) computes one batch and returns
// its flags. The tail goes through the same f on a zero-padded local copy, so a lane's bits do not
// depend on its position. Unroll: 1 or 2 batches per iteration (the same f on each).
template <class T, class A, std::size_t In, std::size_t Out, std::size_t Unroll = 1, class F>
GIMBAL_KERNEL_INLINE void for_each_batch(const T* const* in, T* const* out, std::uint8_t* flags_out, std::size_t n,
                                         F&& f) noexcept {
  using B = batch<T, A>;
  constexpr std::size_t W = B::size;
  static_assert(Unroll == 1 || Unroll == 2);
  // Local copies of the plane pointers: nothing the loop stores to can alias them, so they stay in
  // registers instead of being reloaded after every store.
  const T* src[In];
  T* dst[Out];
  for (std::size_t p = 0; p < In; ++p) src[p] = in[p];
  for (std::size_t p = 0; p < Out; ++p) dst[p] = out[p];
  std::size_t i = 0;
  if constexpr (Unroll == 2) {
    // Two batches per iteration: their independent dependency chains interleave, for kernels
    // long enough that one batch's latency does not hide behind the next iteration's work.
    for (; i + 2 * W <= n; i += 2 * W) {
      B x[In], y[Out], x1[In], y1[Out];
      for (std::size_t p = 0; p < In; ++p) x[p] = B::load_unaligned(src[p] + i), x1[p] = B::load_unaligned(src[p] + i + W);
      const flags_batch<T, A> flags = f(x, y), flags1 = f(x1, y1);
      for (std::size_t p = 0; p < Out; ++p) y[p].store_unaligned(dst[p] + i), y1[p].store_unaligned(dst[p] + i + W);
      if (flags_out) store_flags<T, A>(flags, flags_out + i, W), store_flags<T, A>(flags1, flags_out + i + W, W);
    }
  }
  for (; i + W <= n; i += W) {
    B x[In], y[Out];
    for (std::size_t p = 0; p < In; ++p) x[p] = B::load_unaligned(src[p] + i);
    const flags_batch<T, A> flags = f(x, y);
    for (std::size_t p = 0; p < Out; ++p) y[p].store_unaligned(dst[p] + i);
    if (flags_out) store_flags<T, A>(flags, flags_out + i, W);
  }
  if (i == n) return;
  const std::size_t count = n - i;
  B x[In], y[Out];
  for (std::size_t p = 0; p < In; ++p) {
    alignas(64) T local[W] = {};
    for (std::size_t k = 0; k < count; ++k) local[k] = src[p][i + k];
    x[p] = B::load_aligned(local);
  }
  const flags_batch<T, A> flags = f(x, y);
  for (std::size_t p = 0; p < Out; ++p) {
    alignas(64) T local[W];
    y[p].store_aligned(local);
    for (std::size_t k = 0; k < count; ++k) dst[p][i + k] = local[k];
  }
  if (flags_out) store_flags<T, A>(flags, flags_out + i, count);
}

// Lanes whose |x| <= 2: finite and small enough that no product or sum of squares of the inputs
// overflows. Quiet for NaN (quiet_abs_le). Every entry of a rotation, and of a unit quaternion,
// passes; an input that fails is not a rotation.
template <class T, class A>
GIMBAL_KERNEL_INLINE auto bounded(batch<T, A> x) noexcept {
  return quiet_abs_le<T, A>(x, T(2));
}

// q or -q: w >= 0, and where w == 0 the first non-zero of x, y, z positive; w == 0 becomes +0.
// Sign bits and == only, so NaN raises nothing. NegateVector: of (-x, -y, -z, w), the same bits as
// negating x, y, z first (the odd sequences' vector part, quat_from_half_angles), folded into the
// flip.
// Where no lane has w == 0 (the rule), w alone decides: the same bits without the three compares
// and selects, which cost a fifth of euler_to_quat (measured on AVX-512 float in cache), and w's
// new value is |w| (w ^ its own sign bit).
template <class T, class A, bool NegateVector = false>
GIMBAL_KERNEL_INLINE void canonical_sign(batch<T, A>& x, batch<T, A>& y, batch<T, A>& z, batch<T, A>& w) noexcept {
  using B = batch<T, A>;
  const B zero(T(0)), sign_bit(T(-0.0));
  if (!xsimd::any(w == zero)) [[likely]] {
    // The vector part's flip: w's sign bit, inverted for NegateVector.
    const B flip = NegateVector ? (w & sign_bit) ^ sign_bit : w & sign_bit;
    x = x ^ flip;
    y = y ^ flip;
    z = z ^ flip;
    w = xsimd::abs(w);
    return;
  }
  if constexpr (NegateVector) x = negate<T, A>(x), y = negate<T, A>(y), z = negate<T, A>(z);
  B decides = xsimd::select(y == zero, z, y);
  decides = xsimd::select(x == zero, decides, x);
  decides = xsimd::select(w == zero, decides, w);
  const B flip = decides & sign_bit;
  x = x ^ flip;
  y = y ^ flip;
  z = z ^ flip;
  w = xsimd::abs(w ^ flip);  // w >= 0 already, or +-0, which becomes +0
}

// ---- Euler angles -> quaternion ----

// The quaternion of R_i(a) R_j(b) R_k(c) (intrinsic sequence Seq), canonical sign, from the sines
// and cosines of the half angles, the sines negated for odd sequences (Rcanon(-a, -b, -c)).
template <class T, class A, class Seq>
GIMBAL_KERNEL_INLINE void quat_from_half_angles(batch<T, A> sa, batch<T, A> ca, batch<T, A> sb, batch<T, A> cb,
                                                batch<T, A> sc, batch<T, A> cc, batch<T, A> (&q)[4]) noexcept {
  using B = batch<T, A>;
  B w, x, y, z;  // Rcanon's quaternion
  if constexpr (!Seq::proper) {
    // (ca + sa i)(cb + sb j)(cc + sc k)
    const B ca_cb = ca * cb, sa_sb = sa * sb, sa_cb = sa * cb, ca_sb = ca * sb;
    w = fnmadd(sa_sb, sc, ca_cb * cc);
    x = fmadd(ca_sb, sc, sa_cb * cc);
    y = fnmadd(sa_cb, sc, ca_sb * cc);
    z = fmadd(ca_cb, sc, sa_sb * cc);
  } else {
    // (ca + sa i)(cb + sb j)(cc + sc i) = cb (cos, sin)((a + c)/2) in (w, x), sb (cos, sin)((a - c)/2) in (y, z)
    const B ca_cc = ca * cc, sa_cc = sa * cc;
    w = cb * fnmadd(sa, sc, ca_cc);
    x = cb * fmadd(ca, sc, sa_cc);
    y = sb * fmadd(sa, sc, ca_cc);
    z = sb * fnmadd(ca, sc, sa_cc);
  }
  q[Seq::axis_of[0]] = x;
  q[Seq::axis_of[1]] = y;
  q[Seq::axis_of[2]] = z;
  q[3] = w;
  // After the scatter: "the first non-zero of x, y, z" is about the world's axes, not the
  // sequence's (fuzz regression rotations/euler-to-quat-w0-canonical-sign). Odd sequences (e = -1):
  // the vector part changes sign, in the same flip.
  canonical_sign<T, A, Seq::odd>(q[0], q[1], q[2], q[3]);
}

// A batch with a half angle outside sincos's fast range (huge, infinite or NaN): the full sincos
// (the same reduction inside the range, so a lane's bits do not depend on its neighbours), and a
// NaN sine (a NaN or infinite angle) makes that quaternion the default quiet NaN as a whole: the
// sign and payload of a NaN that the arithmetic propagates depend on the compiler's operand order,
// which differs between copies of the inlined code (measured: the streamed head and the main loop
// gave NaNs of different signs). Out of line: it is rare.
template <class T, class A, class Seq>
[[gnu::noinline]] void quat_from_euler_slow(batch<T, A> ha, batch<T, A> hb, batch<T, A> hc, batch<T, A> (&q)[4]) noexcept {
  using B = batch<T, A>;
  B sa, ca, sb, cb, sc, cc;
  sincos<T, A>(ha, sa, ca);
  sincos<T, A>(hb, sb, cb);
  sincos<T, A>(hc, sc, cc);
  if constexpr (Seq::odd) sa = negate<T, A>(sa), sb = negate<T, A>(sb), sc = negate<T, A>(sc);
  quat_from_half_angles<T, A, Seq>(sa, ca, sb, cb, sc, cc, q);
  const auto bad = is_nan<T, A>(sa + sb + sc);
  const B nan(std::numeric_limits<T>::quiet_NaN());
  for (auto& e : q) e = xsimd::select(bad, nan, e);
}

// The fast path's reduction, sines and cosines, and product from the half angles and
// shift_fast<Seq::odd> of each (as compose_matrix_fast). Odd sequences negate the sines; the
// reduction folds that into the quadrant for free (the same bits as negating them: the polynomial
// is the same, only its sign differs).
template <class T, class A, class Seq>
GIMBAL_KERNEL_INLINE void quat_from_euler_fast(batch<T, A> ha, batch<T, A> hb, batch<T, A> hc, batch<T, A> ta,
                                               batch<T, A> tb, batch<T, A> tc, batch<T, A> (&q)[4]) noexcept {
  using B = batch<T, A>;
  constexpr bool odd = Seq::odd;
  B r[3], s[3], co[3];
  batch<int_for<T>, A> quadrant[3];
  reduce_shifted<T, A, odd>(ha, ta, r[0], quadrant[0]);
  reduce_shifted<T, A, odd>(hb, tb, r[1], quadrant[1]);
  reduce_shifted<T, A, odd>(hc, tc, r[2], quadrant[2]);
  for (int k = 0; k < 3; ++k) sincos_from_reduced<T, A, odd>(r[k], quadrant[k], s[k], co[k]);
  quat_from_half_angles<T, A, Seq>(s[0], co[0], s[1], co[1], s[2], co[2], q);
}

// The quaternion of R_i(a) R_j(b) R_k(c), any angles: checked, a batch with a half angle outside
// the fast range goes to quat_from_euler_slow.
template <class T, class A, class Seq>
GIMBAL_KERNEL_INLINE void quat_from_euler(batch<T, A> a, batch<T, A> b, batch<T, A> c, batch<T, A> (&q)[4]) noexcept {
  using B = batch<T, A>;
  const B half(T(0.5));
  const B ha = a * half, hb = b * half, hc = c * half;
  if (!xsimd::all(in_fast_range<T, A>(ha) && in_fast_range<T, A>(hb) && in_fast_range<T, A>(hc))) [[unlikely]] {
    quat_from_euler_slow<T, A, Seq>(ha, hb, hc, q);
    return;
  }
  constexpr bool odd = Seq::odd;
  quat_from_euler_fast<T, A, Seq>(ha, hb, hc, shift_fast<T, A, odd>(ha), shift_fast<T, A, odd>(hb),
                                  shift_fast<T, A, odd>(hc), q);
}

// The same batch unchecked (AVX-512), as compose_matrix_flagged: quat_from_euler's bits where every
// half angle is inside the fast window (sincos's fast path: the same reduction and polynomials),
// the lanes that are not marked in `flags`, and finite or NaN garbage for them.
template <class T, class A, class Seq>
GIMBAL_KERNEL_INLINE void quat_from_euler_flagged(batch<T, A> a, batch<T, A> b, batch<T, A> c,
                                                  batch<int_for<T>, A>& flags, batch<T, A> (&q)[4]) noexcept {
  using B = batch<T, A>;
  const B half(T(0.5));
  const B ha = clamp_to_fast_range<T, A>(a * half), hb = clamp_to_fast_range<T, A>(b * half),
          hc = clamp_to_fast_range<T, A>(c * half);
  constexpr bool odd = Seq::odd;
  const B ta = shift_fast<T, A, odd>(ha), tb = shift_fast<T, A, odd>(hb), tc = shift_fast<T, A, odd>(hc);
  flag_outside_window<T, A>(flags, ta, tb, tc);
  quat_from_euler_fast<T, A, Seq>(ha, hb, hc, ta, tb, tc, q);
}

// One chunk: in = {a, b, c}, out = {x, y, z, w}; `stream` as for_each_angle_batch.
template <class T, class A, class Seq>
void euler_to_quat(const T* const* in, T* const* out, std::size_t n, bool stream) noexcept {
  using B = batch<T, A>;
  for_each_angle_batch<T, A, 4>(
      in[0], in[1], in[2], out, n, stream,
      [](B x, B y, B z, B(&q)[4]) GIMBAL_LAMBDA_INLINE { quat_from_euler<T, A, Seq>(x, y, z, q); },
      [](B x, B y, B z, batch<int_for<T>, A>& flags, B(&q)[4]) GIMBAL_LAMBDA_INLINE {
        if constexpr (is_avx512<A>) quat_from_euler_flagged<T, A, Seq>(x, y, z, flags, q);
      });
}

// ---- Quaternion -> matrix ----

// The window of squared norms n with |sqrt(n) - 1| <= tolerance, rounded to T.
template <class T>
constexpr T unit_norm2_low(double tolerance) noexcept {
  return static_cast<T>((1 - tolerance) * (1 - tolerance));
}
template <class T>
constexpr T unit_norm2_high(double tolerance) noexcept {
  return static_cast<T>((1 + tolerance) * (1 + tolerance));
}

// Lanes whose squared norm n lies in that window. n must be finite.
template <class T, class A>
GIMBAL_KERNEL_INLINE auto unit_norm(batch<T, A> n, double tolerance) noexcept {
  return (n >= batch<T, A>(unit_norm2_low<T>(tolerance))) && (n <= batch<T, A>(unit_norm2_high<T>(tolerance)));
}

// One chunk: in = {x, y, z, w}, out = the 9 row-major planes of R(q / |q|), NaN for quaternions that
// are not rotations (|norm - 1| > tolerance, or an |entry| > 2, NaN, Inf).
template <class T, class A>
void quat_to_matrix(const T* const* in, T* const* out, std::size_t n, double tolerance) noexcept {
  using B = batch<T, A>;
  for_each_batch<T, A, 4, 9>(in, out, nullptr, n, [tolerance](const B(&q)[4], B(&m)[9]) GIMBAL_LAMBDA_INLINE {
    const B zero(T(0)), one(T(1));
    const auto ok = bounded<T, A>(q[0]) && bounded<T, A>(q[1]) && bounded<T, A>(q[2]) && bounded<T, A>(q[3]);
    // Lanes that are not rotations compute on the identity (no Inf - Inf, no division by 0) and
    // are replaced by NaN at the end.
    const B x = xsimd::select(ok, q[0], zero), y = xsimd::select(ok, q[1], zero), z = xsimd::select(ok, q[2], zero),
            w = xsimd::select(ok, q[3], one);
    const B norm2 = fmadd(x, x, fmadd(y, y, fmadd(z, z, w * w)));
    const auto valid = ok && unit_norm<T, A>(norm2, tolerance);
    const B s = B(T(2)) / xsimd::select(valid, norm2, one);
    const B sx = s * x, sy = s * y, sz = s * z;
    const B xx = sx * x, xy = sx * y, xz = sx * z, xw = sx * w;
    const B yy = sy * y, yz = sy * z, yw = sy * w, zz = sz * z, zw = sz * w;
    m[0] = one - (yy + zz);
    m[1] = xy - zw;
    m[2] = xz + yw;
    m[3] = xy + zw;
    m[4] = one - (xx + zz);
    m[5] = yz - xw;
    m[6] = xz - yw;
    m[7] = yz + xw;
    m[8] = one - (xx + yy);
    const B nan(std::numeric_limits<T>::quiet_NaN());
    for (auto& e : m) e = xsimd::select(valid, e, nan);
    return flags_batch<T, A>(T(0));
  });
}

// ---- Matrix -> quaternion ----

// Shepperd's method with masks on the 9 row-major entries m: the four numbers of the largest of
// 4w^2, 4x^2, 4y^2, 4z^2, which are 4 * (that component) * q, i.e. q times a factor of length 2 to
// 4 and either sign (normalising is the caller's: atan2-based decompositions need not). And which
// lanes are rotations: every |entry| <= 2, |(R^T R - I)(i, j)| <= tolerance, det R > 0; lanes that
// are not compute on the identity (no FP exception) and must be replaced by the caller.
template <class T, class A>
GIMBAL_KERNEL_INLINE auto shepperd_vector(const batch<T, A> (&in)[9], batch<T, A> tol, batch<T, A> (&v)[4]) noexcept {
  using B = batch<T, A>;
  const B zero(T(0)), one(T(1));
  // Every |entry| <= 2 (false for NaN): on AVX-512 one unsigned compare of the largest magnitude's
  // bits (NaN's are above every number's), elsewhere a quiet compare per entry.
  typename B::batch_bool_type ok;
  if constexpr (is_avx512<A>) {
    using I = batch<int_for<T>, A>;
    const I magnitude(static_cast<int_for<T>>(std::is_same_v<T, float> ? 0x7fffffffu : 0x7fffffffffffffffu));
    I largest = xsimd::bitwise_cast<I>(in[0]) & magnitude;
    for (int e = 1; e < 9; ++e) {
      const I bits = xsimd::bitwise_cast<I>(in[e]) & magnitude;
      if constexpr (std::is_same_v<T, float>) largest = _mm512_max_epu32(largest, bits);
      else largest = _mm512_max_epu64(largest, bits);
    }
    const I limit(std::bit_cast<int_for<T>>(T(2)));
    if constexpr (std::is_same_v<T, float>) ok = typename B::batch_bool_type(_mm512_cmple_epu32_mask(largest, limit));
    else ok = typename B::batch_bool_type(_mm512_cmple_epu64_mask(largest, limit));
  } else {
    ok = bounded<T, A>(in[0]);
    for (int e = 1; e < 9; ++e) ok = ok && bounded<T, A>(in[e]);
  }
  // Lanes that fail compute on the identity instead; where every lane passes (the rule), the
  // selects would give back the entries unchanged and are skipped.
  B m[9];
  if (xsimd::all(ok)) [[likely]] {
    for (int e = 0; e < 9; ++e) m[e] = in[e];
  } else {
    for (int e = 0; e < 9; ++e) m[e] = xsimd::select(ok, in[e], (e % 4 == 0) ? one : zero);
  }

  // R^T R - I from the columns; det R = c0 . (c1 x c2). All finite here, so the largest of the six
  // residuals' magnitudes (max is exact) against the tolerance is the six compares in one.
  auto column_dot = [&](int i, int j) GIMBAL_LAMBDA_INLINE { return fmadd(m[i], m[j], fmadd(m[i + 3], m[j + 3], m[i + 6] * m[j + 6])); };
  const B residual =
      xsimd::max(xsimd::max(xsimd::max(xsimd::abs(column_dot(0, 0) - one), xsimd::abs(column_dot(1, 1) - one)),
                            xsimd::abs(column_dot(2, 2) - one)),
                 xsimd::max(xsimd::max(xsimd::abs(column_dot(0, 1)), xsimd::abs(column_dot(0, 2))),
                            xsimd::abs(column_dot(1, 2))));
  const B cross0 = fnmadd(m[7], m[5], m[4] * m[8]);  // (c1 x c2) = (m4 m8 - m7 m5, m7 m2 - m1 m8, m1 m5 - m4 m2)
  const B cross1 = fnmadd(m[1], m[8], m[7] * m[2]);
  const B cross2 = fnmadd(m[4], m[2], m[1] * m[5]);
  const B det = fmadd(m[0], cross0, fmadd(m[3], cross1, m[6] * cross2));
  const auto valid = ok && residual <= tol && det > zero;

  // 4w^2, 4x^2, 4y^2, 4z^2 from the trace and the diagonal; the largest is >= 1 (they sum to 4).
  const B dw = one + m[0] + m[4] + m[8];
  const B dx = one + m[0] - m[4] - m[8];
  const B dy = one - m[0] + m[4] - m[8];
  const B dz = one - m[0] - m[4] + m[8];
  const B wx = m[7] - m[5], wy = m[2] - m[6], wz = m[3] - m[1];  // 4wx, 4wy, 4wz
  const B xy = m[1] + m[3], xz = m[2] + m[6], yz = m[5] + m[7];  // 4xy, 4xz, 4yz
  // The first of w, x, y, z whose number is the largest, with three compares: x's is
  // dx >= dy && dx >= dz, i.e. dx == max(dx, dy, dz); w's is dw >= that max.
  const auto use_y = dy >= dz;
  const B largest_xyz = xsimd::max(dx, xsimd::max(dy, dz));
  const auto use_x = dx == largest_xyz;
  const auto use_w = dw >= largest_xyz;
  v[0] = xsimd::select(use_w, wx, xsimd::select(use_x, dx, xsimd::select(use_y, xy, xz)));
  v[1] = xsimd::select(use_w, wy, xsimd::select(use_x, xy, xsimd::select(use_y, dy, yz)));
  v[2] = xsimd::select(use_w, wz, xsimd::select(use_x, xz, xsimd::select(use_y, yz, dz)));
  v[3] = xsimd::select(use_w, dw, xsimd::select(use_x, wx, xsimd::select(use_y, wy, wz)));
  return valid;
}

// The canonical unit quaternion of m (Shepperd's vector normalised), NaN where m is not a rotation.
template <class T, class A>
GIMBAL_KERNEL_INLINE auto quat_from_matrix(const batch<T, A> (&in)[9], double tolerance, batch<T, A> (&q)[4]) noexcept {
  using B = batch<T, A>;
  B v[4];
  const auto valid = shepperd_vector<T, A>(in, B(static_cast<T>(tolerance)), v);
  const B inv_norm = B(T(1)) / xsimd::sqrt(fmadd(v[0], v[0], fmadd(v[1], v[1], fmadd(v[2], v[2], v[3] * v[3]))));
  for (int k = 0; k < 4; ++k) q[k] = v[k] * inv_norm;
  canonical_sign<T, A>(q[0], q[1], q[2], q[3]);
  const B nan(std::numeric_limits<T>::quiet_NaN());
  for (auto& e : q) e = xsimd::select(valid, e, nan);
  return valid;
}

// One chunk: in = the 9 planes, out = {x, y, z, w}.
template <class T, class A>
void matrix_to_quat(const T* const* in, T* const* out, std::size_t n, double tolerance) noexcept {
  using B = batch<T, A>;
  for_each_batch<T, A, 9, 4>(in, out, nullptr, n, [tolerance](const B(&m)[9], B(&q)[4]) GIMBAL_LAMBDA_INLINE {
    quat_from_matrix<T, A>(m, tolerance, q);
    return flags_batch<T, A>(T(0));
  });
}

}  // namespace gimbal::kernels
