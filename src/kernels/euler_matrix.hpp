// Kernel: Euler angles -> 9 planes of rotation-matrix entries, for one intrinsic sequence.
//
// Any of the 12 intrinsic sequences R = R_i(a) R_j(b) R_k(c) is a canonical one conjugated by the
// permutation P that maps (x, y, z) to (i, j, k'), k' being k for Tait-Bryan and the unused axis
// for proper Euler sequences: P R_x(t) P^T = R_i(det(P) t), so
//   R_i(a) R_j(b) R_k(c) = P * Rcanon(e a, e b, e c) * P^T,   e = det(P) = +-1,
// with Rcanon = Rx Ry Rz (Tait-Bryan) or Rx Ry Rx (proper Euler); see Shoemake, "Euler Angle
// Conversion", Graphics Gems IV (1994) for the same idea. The permutation and the sign are template
// parameters, so the compiler folds them away: one formula, 12 sequences, no branches.
// (Extrinsic sequences are intrinsic ones with the angles swapped; the API layer does that.)
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>

#include "simd.hpp"
#include "sincos.hpp"

namespace gimbal::kernels {

template <int I, int J, int K>
struct sequence {
  static constexpr bool proper = I == K;
  static constexpr int third = proper ? 3 - I - J : K;  // the axis P maps z to
  static constexpr int axis_of[3] = {I, J, third};
  static constexpr bool odd = (J - I + 3) % 3 != 1;  // (I, J, third) is an odd permutation
};

// The product from the six sines and cosines (sines already signed by the permutation's parity),
// scattered to the sequence's entries.
template <class T, class A, class Seq>
GIMBAL_KERNEL_INLINE void matrix_from_sincos(batch<T, A> sa, batch<T, A> ca, batch<T, A> sb, batch<T, A> cb, batch<T, A> sc,
                               batch<T, A> cc, batch<T, A> (&m)[9]) noexcept {
  using B = batch<T, A>;
  const B zero(T(0));
  B canon[9];
  // -(x * y) is written fnmadd(x, y, 0): one instruction instead of a multiply and a sign flip.
  // Rows 1 and 2 (Tait-Bryan), resp. rows 1 and 2 of columns 1 and 2 (proper Euler), are the four
  // products of (ca, sa) with (cc, sc), each paired with b's sine or cosine by one multiply-add:
  // 12 multiplies in all, on the two FMA pipes that bound this kernel in cache, none on the adders,
  // and two roundings per entry (measured 3-5% faster at N = 32768 in float than Gauss's
  // three-multiplication complex products, which needed 4 additions more and a longer chain).
  const B ca_cc = ca * cc, sa_cc = sa * cc;
  if constexpr (!Seq::proper) {  // Rx(a) Ry(b) Rz(c)
    const B ca_sc = ca * sc, sa_sc = sa * sc;
    canon[0] = cb * cc;
    canon[1] = fnmadd(cb, sc, zero);
    canon[2] = sb;
    canon[3] = fmadd(sb, sa_cc, ca_sc);   // ca sc + sa sb cc
    canon[4] = fnmadd(sb, sa_sc, ca_cc);  // ca cc - sa sb sc
    canon[5] = fnmadd(sa, cb, zero);
    canon[6] = fnmadd(sb, ca_cc, sa_sc);  // sa sc - ca sb cc
    canon[7] = fmadd(sb, ca_sc, sa_cc);   // sa cc + ca sb sc
    canon[8] = ca * cb;
  } else {  // Rx(a) Ry(b) Rx(c), with the sine products negated so that every entry is one fmadd/fnmadd
    const B minus_ca_sc = fnmadd(ca, sc, zero), minus_sa_sc = fnmadd(sa, sc, zero);
    canon[0] = cb;
    canon[1] = sb * sc;
    canon[2] = sb * cc;
    canon[3] = sa * sb;
    canon[4] = fmadd(cb, minus_sa_sc, ca_cc);   // ca cc - sa cb sc
    canon[5] = fnmadd(cb, sa_cc, minus_ca_sc);  // -ca sc - sa cb cc
    canon[6] = fnmadd(ca, sb, zero);
    canon[7] = fnmadd(cb, minus_ca_sc, sa_cc);  // sa cc + ca cb sc
    canon[8] = fmadd(cb, ca_cc, minus_sa_sc);   // ca cb cc - sa sc
  }
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) m[3 * Seq::axis_of[row] + Seq::axis_of[col]] = canon[3 * row + col];
}

template <class T, class A, class Seq>
inline void signed_matrix(batch<T, A> sa, batch<T, A> ca, batch<T, A> sb, batch<T, A> cb, batch<T, A> sc,
                          batch<T, A> cc, batch<T, A> (&m)[9]) noexcept {
  if constexpr (Seq::odd)
    matrix_from_sincos<T, A, Seq>(negate<T, A>(sa), ca, negate<T, A>(sb), cb, negate<T, A>(sc), cc, m);
  else matrix_from_sincos<T, A, Seq>(sa, ca, sb, cb, sc, cc, m);
}

// A batch with at least one angle outside sincos's fast range (huge, infinite or NaN): the full
// sincos, and a NaN or infinite angle (NaN sine) makes that matrix NaN as a whole, not only the
// entries that depend on the bad angle. Out of line: it is rare.
template <class T, class A, class Seq>
[[gnu::noinline]] void compose_matrix_slow(batch<T, A> a, batch<T, A> b, batch<T, A> c, batch<T, A> (&m)[9]) noexcept {
  using B = batch<T, A>;
  // The same reduction as compose_matrix's fast path, so a lane's bits do not depend on whether a
  // neighbour sent the batch here. Coarse (AbsoluteOnly): the entries are held to absolute bounds
  // (1e-6 in float, 1e-14 in double), which the cheaper reduction and, in float, the shorter
  // cosine keep: the worst double entry error is 4.72e-16 either way.
  constexpr bool coarse = true;
  B sa, ca, sb, cb, sc, cc;
  sincos<T, A, coarse>(a, sa, ca);
  sincos<T, A, coarse>(b, sb, cb);
  sincos<T, A, coarse>(c, sc, cc);
  signed_matrix<T, A, Seq>(sa, ca, sb, cb, sc, cc, m);
  const auto bad = is_nan<T, A>(sa + sb + sc);
  const B nan(std::numeric_limits<T>::quiet_NaN());
  for (auto& e : m) e = xsimd::select(bad, nan, e);
}

// The fast path's reduction, sines and cosines, and product, from x and shift_fast(x) per angle.
template <class T, class A, class Seq>
GIMBAL_KERNEL_INLINE void compose_matrix_fast(batch<T, A> a, batch<T, A> b, batch<T, A> c, batch<T, A> ta,
                                              batch<T, A> tb, batch<T, A> tc, batch<T, A> (&m)[9]) noexcept {
  using B = batch<T, A>;
  B ra, rb, rc, sa, ca, sb, cb, sc, cc;
  batch<int_for<T>, A> qa, qb, qc;
  // Odd permutations negate the sines; the reduction folds that into the quadrant for free.
  constexpr bool coarse = true;  // see compose_matrix_slow
  reduce_shifted<T, A, Seq::odd, coarse>(a, ta, ra, qa);
  reduce_shifted<T, A, Seq::odd, coarse>(b, tb, rb, qb);
  reduce_shifted<T, A, Seq::odd, coarse>(c, tc, rc, qc);
  sincos_from_reduced<T, A, Seq::odd, coarse>(ra, qa, sa, ca);
  sincos_from_reduced<T, A, Seq::odd, coarse>(rb, qb, sb, cb);
  sincos_from_reduced<T, A, Seq::odd, coarse>(rc, qc, sc, cc);
  matrix_from_sincos<T, A, Seq>(sa, ca, sb, cb, sc, cc, m);
}

// Computes the 9 entries (row-major) of R_i(a) R_j(b) R_k(c) for one batch, checked: a batch with a
// lane outside the fast range goes to compose_matrix_slow.
template <class T, class A, class Seq>
GIMBAL_KERNEL_INLINE void compose_matrix(batch<T, A> a, batch<T, A> b, batch<T, A> c, batch<T, A> (&m)[9]) noexcept {
  if (!xsimd::all(in_fast_range<T, A>(a) && in_fast_range<T, A>(b) && in_fast_range<T, A>(c))) [[unlikely]] {
    compose_matrix_slow<T, A, Seq>(a, b, c, m);
    return;
  }
  compose_matrix_fast<T, A, Seq>(a, b, c, shift_fast<T, A, Seq::odd>(a), shift_fast<T, A, Seq::odd>(b),
                                 shift_fast<T, A, Seq::odd>(c), m);
}

// The same batch unchecked, for the hot loop: no branch, and lanes outside the fast window marked
// in `flags` (see flag_outside_window) instead. m is compose_matrix's bits if the batch has no such
// lane, and finite or NaN garbage otherwise (clamp_to_fast_range: never an FP exception), to be
// replaced by the caller.
template <class T, class A, class Seq>
GIMBAL_KERNEL_INLINE void compose_matrix_flagged(batch<T, A> a, batch<T, A> b, batch<T, A> c,
                                                 batch<int_for<T>, A>& flags, batch<T, A> (&m)[9]) noexcept {
  a = clamp_to_fast_range<T, A>(a);
  b = clamp_to_fast_range<T, A>(b);
  c = clamp_to_fast_range<T, A>(c);
  const batch<T, A> ta = shift_fast<T, A, Seq::odd>(a), tb = shift_fast<T, A, Seq::odd>(b),
                    tc = shift_fast<T, A, Seq::odd>(c);
  flag_outside_window<T, A>(flags, ta, tb, tc);
  compose_matrix_fast<T, A, Seq>(a, b, c, ta, tb, tc, m);
}

// The batch loop of the kernels from three angle planes to Out output planes (euler_to_matrix,
// euler_to_quat): checked(a, b, c, out) computes one batch for any angles; flagged(a, b, c, flags,
// out) the same bits where every lane is inside the fast window, marking the lanes that are not in
// flags (AVX-512 only, see flag_outside_window). `stream`: non-temporal stores where the outputs
// allow (all planes with the same alignment phase); the head and tail that do not fill a whole
// aligned batch go through `checked` on a padded local copy.
template <class T, class A, std::size_t Out, class Checked, class Flagged>
GIMBAL_KERNEL_INLINE void for_each_angle_batch(const T* a, const T* b, const T* c, T* const* out, std::size_t n,
                                               bool stream, Checked checked_fn, Flagged flagged_fn) noexcept {
  using B = batch<T, A>;
  constexpr std::size_t W = B::size;
  constexpr std::size_t bytes = sizeof(B);

  auto padded = [&](std::size_t at, std::size_t count) {
    alignas(64) T la[W] = {}, lb[W] = {}, lc[W] = {};
    for (std::size_t k = 0; k < count; ++k) la[k] = a[at + k], lb[k] = b[at + k], lc[k] = c[at + k];
    B m[Out];
    checked_fn(B::load_aligned(la), B::load_aligned(lb), B::load_aligned(lc), m);
    for (std::size_t e = 0; e < Out; ++e) {
      alignas(64) T lo[W];
      m[e].store_aligned(lo);
      for (std::size_t k = 0; k < count; ++k) out[e][at + k] = lo[k];
    }
  };

  // The hot loops use copies of the pointers that nothing else can see: the originals are captured
  // by `padded`, and the out-of-line slow path in the loop would make the compiler reload them from
  // memory in every iteration (measured: 12 extra loads per batch, ~5% in cache).
  const T* const pa = a;
  const T* const pb = b;
  const T* const pc = c;
  T* o[Out];
  for (std::size_t e = 0; e < Out; ++e) o[e] = out[e];

  // The whole batches from `begin` on; returns the end. On AVX-512, in blocks: a block runs
  // unchecked (`flagged`: no branch per batch), and in the rare block with a lane outside the fast
  // window (a huge or non-finite angle) every batch is computed again, checked, over the garbage.
  // A lane gets the same bits either way. Measured for euler_to_matrix (float, N = 32768): 3-5%
  // faster than the checked loop, which branches on every batch's angles (a copy of that loop with
  // the branch simply removed, not a correct kernel, was 7% faster). SSE2 and AVX2 keep the checked
  // loop: without vrangep and vpternlog the unchecked path's clamp and flags cost more than the check.
  auto whole_batches = [&](std::size_t begin, auto store) GIMBAL_LAMBDA_INLINE {
    const std::size_t end = begin + (n - begin) / W * W;
    auto checked = [&](std::size_t from, std::size_t to) GIMBAL_LAMBDA_INLINE {
      for (std::size_t j = from; j < to; j += W) {
        B m[Out];
        checked_fn(B::load_unaligned(pa + j), B::load_unaligned(pb + j), B::load_unaligned(pc + j), m);
        store(j, m);
      }
    };
    if constexpr (is_avx512<A>) {
      constexpr std::size_t block = 32 * W;
      for (std::size_t at = begin; at < end;) {
        const std::size_t stop = end - at > block ? at + block : end;
        batch<int_for<T>, A> flags(0);
        for (std::size_t j = at; j < stop; j += W) {
          B m[Out];
          flagged_fn(B::load_unaligned(pa + j), B::load_unaligned(pb + j), B::load_unaligned(pc + j), flags, m);
          store(j, m);
        }
        if (!all_inside_window<T, A>(flags)) [[unlikely]] checked(at, stop);
        at = stop;
      }
    } else {
      checked(begin, end);
    }
    return end;
  };

  std::size_t i = 0;
  if (stream) {
    const auto phase = reinterpret_cast<std::uintptr_t>(o[0]) % bytes;
    for (std::size_t e = 1; e < Out; ++e)
      if (reinterpret_cast<std::uintptr_t>(o[e]) % bytes != phase) stream = false;
    if (phase % sizeof(T) != 0) stream = false;
    if (stream) {
      std::size_t head = (bytes - phase) % bytes / sizeof(T);
      if (head > n) head = n;
      if (head) padded(0, head);
      i = head;
      i = whole_batches(i, [&](std::size_t at, const B(&m)[Out]) GIMBAL_LAMBDA_INLINE {
        for (std::size_t e = 0; e < Out; ++e) store_stream<T, A>(o[e] + at, m[e]);
      });
      stream_fence<A>();
    }
  }
  i = whole_batches(i, [&](std::size_t at, const B(&m)[Out]) GIMBAL_LAMBDA_INLINE {
    for (std::size_t e = 0; e < Out; ++e) m[e].store_unaligned(o[e] + at);
  });
  if (i < n) padded(i, n - i);
}

// One chunk: n orientations from a, b, c to out[0..8] (see for_each_angle_batch).
template <class T, class A, class Seq>
void euler_to_matrix(const T* a, const T* b, const T* c, T* const* out, std::size_t n, bool stream) noexcept {
  using B = batch<T, A>;
  for_each_angle_batch<T, A, 9>(
      a, b, c, out, n, stream,
      [](B x, B y, B z, B(&m)[9]) GIMBAL_LAMBDA_INLINE { compose_matrix<T, A, Seq>(x, y, z, m); },
      [](B x, B y, B z, batch<int_for<T>, A>& flags, B(&m)[9]) GIMBAL_LAMBDA_INLINE {
        if constexpr (is_avx512<A>) compose_matrix_flagged<T, A, Seq>(x, y, z, flags, m);
      });
}

}  // namespace gimbal::kernels
