// Kernels: rotations (and rigid transforms) applied to points, for one target.
//
// One driver runs every point kernel: for each batch of W points it loads them (from packed xyz or
// from three planes), gets the batch's rotation (one fixed R and t, N matrices, or N angle triples
// composed on the fly), applies it and stores the result. The policies below say where points and
// rotations come from; the driver says how the chunk is walked:
//   - when streaming, a padded head up to the first index from which the output is batch-aligned,
//     then whole batches with non-temporal stores, then an sfence;
//   - otherwise whole batches with unaligned loads and stores;
//   - the tail (and the head) through the same SIMD code on a zero-padded local copy, so that a
//     point's result does not depend on where it falls in the batch, chunk or buffer.
// out == in is allowed everywhere: every batch is loaded before any of its outputs is stored.
//
// Non-finite inputs: a NaN or +-Inf in a point (or in its matrix, or its angles) makes the three
// outputs of that point NaN and nothing else. The check compares magnitudes quietly (no FE_INVALID
// on NaN) before any arithmetic; in the rare batches with a bad lane, that lane's inputs are zeroed
// first (so that Inf * 0 or Inf - Inf never raise FE_INVALID) and its outputs set to NaN after.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>

#include "euler_matrix.hpp"
#include "points_table.hpp"
#include "points_transpose.hpp"
#include "simd.hpp"

namespace gimbal::kernels::points {

inline constexpr std::size_t no_alignment = static_cast<std::size_t>(-1);

// Lanes where x is finite, found without raising FE_INVALID.
template <class T, class A>
inline auto finite_lanes(batch<T, A> x) noexcept {
  return quiet_abs_le<T, A>(x, std::numeric_limits<T>::max());
}

// Lanes where x, y and z are all finite.
template <class T, class A>
inline auto finite_probe(batch<T, A> x, batch<T, A> y, batch<T, A> z) noexcept {
  return finite_lanes<T, A>(x) && finite_lanes<T, A>(y) && finite_lanes<T, A>(z);
}

// Zero in the lanes that are not ok, so that the arithmetic on them raises nothing.
template <class T, class A, class Mask>
inline void scrub(const Mask& ok, batch<T, A>& v) noexcept {
  v = xsimd::select(ok, v, batch<T, A>(T(0)));
}

// NaN in all three outputs of the lanes that are not ok.
template <class T, class A, class Mask>
inline void poison(const Mask& ok, batch<T, A>& x, batch<T, A>& y, batch<T, A>& z) noexcept {
  const batch<T, A> nan(std::numeric_limits<T>::quiet_NaN());
  x = xsimd::select(ok, x, nan);
  y = xsimd::select(ok, y, nan);
  z = xsimd::select(ok, z, nan);
}

// (x, y, z) <- m (x, y, z) (+ t): each output one product and two fused multiply-adds (or three
// fused multiply-adds from t), in the order m0 x, m1 y, m2 z.
template <class T, class A, bool Translate>
GIMBAL_KERNEL_INLINE void multiply(const batch<T, A> (&m)[9], const batch<T, A>* t, batch<T, A>& x, batch<T, A>& y,
                     batch<T, A>& z) noexcept {
  batch<T, A> out[3];
  for (int row = 0; row < 3; ++row) {
    batch<T, A> acc;
    if constexpr (Translate) acc = fmadd(m[3 * row], x, t[row]);
    else acc = m[3 * row] * x;
    acc = fmadd(m[3 * row + 1], y, acc);
    out[row] = fmadd(m[3 * row + 2], z, acc);
  }
  x = out[0];
  y = out[1];
  z = out[2];
}

// (x, y, z) <- m (x, y, z) for per-point matrices m, where `ok` marks the lanes whose point and
// matrix are finite: the others are zeroed before the arithmetic and NaN after (see the top).
template <class T, class A, class Mask>
GIMBAL_KERNEL_INLINE void multiply_per_point(const Mask& ok, batch<T, A> (&m)[9], batch<T, A>& x, batch<T, A>& y,
                               batch<T, A>& z) noexcept {
  if (xsimd::all(ok)) [[likely]] {
    multiply<T, A, false>(m, nullptr, x, y, z);
    return;
  }
  scrub<T, A>(ok, x), scrub<T, A>(ok, y), scrub<T, A>(ok, z);
  for (auto& e : m) scrub<T, A>(ok, e);
  multiply<T, A, false>(m, nullptr, x, y, z);
  poison<T, A>(ok, x, y, z);
}

// Read prefetch of `bytes` from byte `at` of p, as integers (no pointer is formed past a buffer; a
// prefetch never faults). Templated on the arch for the reason given at aligned_from.
inline constexpr std::size_t prefetch_batches = 8;
template <class A, class T>
GIMBAL_KERNEL_INLINE void prefetch_bytes(const T* p, std::size_t at, std::size_t bytes) noexcept {
  const auto base = reinterpret_cast<std::uintptr_t>(p) + at;
  for (std::size_t b = 0; b < bytes; b += 64) __builtin_prefetch(reinterpret_cast<const void*>(base + b), 0, 0);
}

// First index h < W from which `out + records * h` is aligned to `bytes`, or no_alignment.
// Templated on the arch too, although it does not use it: a template instantiated alike in every
// target TU would be one weak symbol, and the linker may keep the AVX-512 build of it for all
// (the ODR check caught exactly this in an unoptimised build).
template <class A, class T>
std::size_t aligned_from(const T* out, std::size_t records, std::size_t width, std::size_t bytes) noexcept {
  const auto address = reinterpret_cast<std::uintptr_t>(out);
  if (address % sizeof(T) != 0) return no_alignment;
  for (std::size_t h = 0; h < width; ++h)
    if ((address + records * h * sizeof(T)) % bytes == 0) return h;
  return no_alignment;
}

// ---- Where the points are ----

// Packed xyz: point i is in[3i], in[3i+1], in[3i+2].
template <class T, class A>
struct packed {
  using B = batch<T, A>;
  static constexpr std::size_t W = B::size;
  const T* in;
  T* out;

  GIMBAL_KERNEL_INLINE void load(std::size_t i, B& x, B& y, B& z) const noexcept { xyz::load<T, A>(in + 3 * i, x, y, z); }
  template <bool Stream>
  GIMBAL_KERNEL_INLINE void store(std::size_t i, B x, B y, B z) const noexcept {
    xyz::store<T, A, Stream>(out + 3 * i, x, y, z);
  }
  std::size_t stream_from() const noexcept { return aligned_from<A>(out, 3, W, sizeof(B)); }
  GIMBAL_KERNEL_INLINE void prefetch(std::size_t i) const noexcept { prefetch_bytes<A>(in, 3 * i * sizeof(T), 3 * W * sizeof(T)); }

  struct local {
    alignas(64) T in[3 * W];
    alignas(64) T out[3 * W];
  };
  packed padded(local& s, std::size_t i, std::size_t count) const noexcept {
    std::fill(std::begin(s.in), std::end(s.in), T(0));
    std::copy(in + 3 * i, in + 3 * (i + count), s.in);
    return {s.in, s.out};
  }
  void unpad(const local& s, std::size_t i, std::size_t count) const noexcept {
    std::copy(s.out, s.out + 3 * count, out + 3 * i);
  }
};

// Three planes: point i is (in[0][i], in[1][i], in[2][i]).
template <class T, class A>
struct planar {
  using B = batch<T, A>;
  static constexpr std::size_t W = B::size;
  const T* in[3];
  T* out[3];

  GIMBAL_KERNEL_INLINE void load(std::size_t i, B& x, B& y, B& z) const noexcept {
    x = B::load_unaligned(in[0] + i);
    y = B::load_unaligned(in[1] + i);
    z = B::load_unaligned(in[2] + i);
  }
  template <bool Stream>
  GIMBAL_KERNEL_INLINE void store(std::size_t i, B x, B y, B z) const noexcept {
    if constexpr (Stream) {
      store_stream<T, A>(out[0] + i, x);
      store_stream<T, A>(out[1] + i, y);
      store_stream<T, A>(out[2] + i, z);
    } else {
      x.store_unaligned(out[0] + i);
      y.store_unaligned(out[1] + i);
      z.store_unaligned(out[2] + i);
    }
  }
  GIMBAL_KERNEL_INLINE void prefetch(std::size_t) const noexcept {}
  // Streams only when the three planes have the same alignment phase.
  std::size_t stream_from() const noexcept {
    const std::size_t h = aligned_from<A>(out[0], 1, W, sizeof(B));
    for (int k = 1; k < 3; ++k)
      if (aligned_from<A>(out[k], 1, W, sizeof(B)) != h) return no_alignment;
    return h;
  }

  struct local {
    alignas(64) T in[3][W];
    alignas(64) T out[3][W];
  };
  planar padded(local& s, std::size_t i, std::size_t count) const noexcept {
    for (int k = 0; k < 3; ++k) {
      std::fill(std::begin(s.in[k]), std::end(s.in[k]), T(0));
      std::copy(in[k] + i, in[k] + i + count, s.in[k]);
    }
    return {{s.in[0], s.in[1], s.in[2]}, {s.out[0], s.out[1], s.out[2]}};
  }
  void unpad(const local& s, std::size_t i, std::size_t count) const noexcept {
    for (int k = 0; k < 3; ++k) std::copy(s.out[k], s.out[k] + count, out[k] + i);
  }
};

// ---- Where the rotations come from ----

// One R (and t) for every point.
template <class T, class A, bool Translate>
struct fixed_rotation {
  using B = batch<T, A>;
  B m[9];
  B t[3];

  explicit fixed_rotation(const T* rigid) noexcept {
    for (int e = 0; e < 9; ++e) m[e] = B(rigid[e]);
    for (int k = 0; k < 3; ++k) t[k] = B(rigid[9 + k]);
  }
  GIMBAL_KERNEL_INLINE void apply(std::size_t, B& x, B& y, B& z) const noexcept {
    const auto ok = finite_probe<T, A>(x, y, z);
    if (xsimd::all(ok)) [[likely]] {
      multiply<T, A, Translate>(m, t, x, y, z);
      return;
    }
    scrub<T, A>(ok, x), scrub<T, A>(ok, y), scrub<T, A>(ok, z);
    multiply<T, A, Translate>(m, t, x, y, z);
    poison<T, A>(ok, x, y, z);
  }
  GIMBAL_KERNEL_INLINE void prefetch(std::size_t) const noexcept {}
  struct local {};
  const fixed_rotation& padded(local&, std::size_t, std::size_t) const noexcept { return *this; }
};

// Matrix i (9 row-major planes) for point i.
template <class T, class A>
struct each_matrix {
  using B = batch<T, A>;
  static constexpr std::size_t W = B::size;
  const T* planes[9];

  GIMBAL_KERNEL_INLINE void apply(std::size_t i, B& x, B& y, B& z) const noexcept {
    B m[9];
    auto ok = finite_probe<T, A>(x, y, z);
    for (int e = 0; e < 9; ++e) {
      m[e] = B::load_unaligned(planes[e] + i);
      ok = ok && finite_lanes<T, A>(m[e]);
    }
    multiply_per_point<T, A>(ok, m, x, y, z);
  }
  GIMBAL_KERNEL_INLINE void prefetch(std::size_t i) const noexcept {
    for (int e = 0; e < 9; ++e) prefetch_bytes<A>(planes[e], i * sizeof(T), W * sizeof(T));
  }
  struct local {
    alignas(64) T planes[9][W];
  };
  each_matrix padded(local& s, std::size_t i, std::size_t count) const noexcept {
    each_matrix out{};
    for (int e = 0; e < 9; ++e) {
      std::fill(std::begin(s.planes[e]), std::end(s.planes[e]), T(0));
      std::copy(planes[e] + i, planes[e] + i + count, s.planes[e]);
      out.planes[e] = s.planes[e];
    }
    return out;
  }
};

// R(a[i], b[i], c[i]) of sequence Seq for point i, composed in registers (never stored).
template <class T, class A, class Seq>
struct each_euler {
  using B = batch<T, A>;
  static constexpr std::size_t W = B::size;
  const T* a;
  const T* b;
  const T* c;

  GIMBAL_KERNEL_INLINE void apply(std::size_t i, B& x, B& y, B& z) const noexcept {
    const B va = B::load_unaligned(a + i), vb = B::load_unaligned(b + i), vc = B::load_unaligned(c + i);
    B m[9];  // all (quiet) NaN for a non-finite angle: NaN * x raises nothing and gives NaN
    compose_matrix<T, A, Seq>(va, vb, vc, m);
    multiply_per_point<T, A>(finite_probe<T, A>(x, y, z), m, x, y, z);
  }
  GIMBAL_KERNEL_INLINE void prefetch(std::size_t i) const noexcept {
    prefetch_bytes<A>(a, i * sizeof(T), W * sizeof(T));
    prefetch_bytes<A>(b, i * sizeof(T), W * sizeof(T));
    prefetch_bytes<A>(c, i * sizeof(T), W * sizeof(T));
  }
  struct local {
    alignas(64) T angles[3][W];
  };
  each_euler padded(local& s, std::size_t i, std::size_t count) const noexcept {
    const T* src[3] = {a, b, c};
    for (int k = 0; k < 3; ++k) {
      std::fill(std::begin(s.angles[k]), std::end(s.angles[k]), T(0));
      std::copy(src[k] + i, src[k] + i + count, s.angles[k]);
    }
    return {s.angles[0], s.angles[1], s.angles[2]};
  }
};

// ---- The driver ----

template <class T, class A, class Points, class Rotation>
void run(const Points& points, const Rotation& rotation, std::size_t n, bool stream) noexcept {
  constexpr std::size_t W = batch<T, A>::size;
  auto whole = [&](std::size_t i, auto streaming) GIMBAL_LAMBDA_INLINE {
    points.prefetch(i + prefetch_batches * W);
    rotation.prefetch(i + prefetch_batches * W);
    batch<T, A> x, y, z;
    points.load(i, x, y, z);
    rotation.apply(i, x, y, z);
    points.template store<decltype(streaming)::value>(i, x, y, z);
  };
  auto padded = [&](std::size_t i, std::size_t count) {
    typename Points::local point_copy;
    typename Rotation::local rotation_copy;
    const Points local_points = points.padded(point_copy, i, count);
    const auto& local_rotation = rotation.padded(rotation_copy, i, count);
    batch<T, A> x, y, z;
    local_points.load(0, x, y, z);
    local_rotation.apply(0, x, y, z);
    local_points.template store<false>(0, x, y, z);
    points.unpad(point_copy, i, count);
  };

  std::size_t i = 0;
  if (stream) {
    const std::size_t head = points.stream_from();
    if (head != no_alignment) {
      i = std::min(head, n);
      if (i) padded(0, i);
      for (; i + W <= n; i += W) whole(i, std::true_type{});
      stream_fence<A>();
    }
  }
  for (; i + W <= n; i += W) whole(i, std::false_type{});
  if (i < n) padded(i, n - i);
}

// ---- The table entries ----

template <class T, class A, bool Translate>
void rotate_packed(const T* rigid, const T* in, T* out, std::size_t n, bool stream) noexcept {
  run<T, A>(packed<T, A>{in, out}, fixed_rotation<T, A, Translate>(rigid), n, stream);
}

template <class T, class A, bool Translate>
void rotate_soa(const T* rigid, const T* const* in, T* const* out, std::size_t n, bool stream) noexcept {
  run<T, A>(planar<T, A>{{in[0], in[1], in[2]}, {out[0], out[1], out[2]}}, fixed_rotation<T, A, Translate>(rigid), n,
            stream);
}

template <class T, class A>
void rotate_each_packed(const T* const* matrices, const T* in, T* out, std::size_t n, bool stream) noexcept {
  each_matrix<T, A> rotation{};
  for (int e = 0; e < 9; ++e) rotation.planes[e] = matrices[e];
  run<T, A>(packed<T, A>{in, out}, rotation, n, stream);
}

template <class T, class A>
void rotate_each_soa(const T* const* matrices, const T* const* in, T* const* out, std::size_t n, bool stream) noexcept {
  each_matrix<T, A> rotation{};
  for (int e = 0; e < 9; ++e) rotation.planes[e] = matrices[e];
  run<T, A>(planar<T, A>{{in[0], in[1], in[2]}, {out[0], out[1], out[2]}}, rotation, n, stream);
}

template <class T, class A, class Seq>
void rotate_euler_packed(const T* a, const T* b, const T* c, const T* in, T* out, std::size_t n, bool stream) noexcept {
  run<T, A>(packed<T, A>{in, out}, each_euler<T, A, Seq>{a, b, c}, n, stream);
}

template <class T, class A, class Seq>
void rotate_euler_soa(const T* a, const T* b, const T* c, const T* const* in, T* const* out, std::size_t n,
                      bool stream) noexcept {
  run<T, A>(planar<T, A>{{in[0], in[1], in[2]}, {out[0], out[1], out[2]}}, each_euler<T, A, Seq>{a, b, c}, n,
            stream);
}

}  // namespace gimbal::kernels::points
