// The way back: rotation matrices and quaternions to Euler angles, conversion between conventions,
// with gimbal lock reported per element; and unwrapping of Euler-angle time series.
//
// Common to every call below (and see quaternion.hpp for the quaternion layout, the invalid-input
// rule and rotation_tolerance):
// - Ranges, as scipy's Rotation.as_euler: the first and third angle in [-pi, pi], the middle one
//   in [-pi/2, pi/2] (Tait-Bryan sequences) or [0, pi] (proper Euler). "pi" is T's value nearest
//   to pi; an angle that is exactly +-pi comes out with the same sign on every target and in float
//   and double.
// - Method: Bernardes & Viollet, "Quaternion to Euler angles conversion: a direct, general and
//   computationally efficient method", PLoS ONE 17(11): e0276302 (2022), which scipy >= 1.11
//   uses: the quaternion's components along the sequence's axes form two pairs whose atan2 are the
//   half sum and half difference of the outer angles; the middle angle, 2 atan2 of the pairs'
//   lengths in the paper, is taken as one atan2 of their squared lengths S and D (for Tait-Bryan
//   atan2(S - D, 2 sqrt(S D)) with S - D computed without cancellation, for proper Euler
//   atan2(2 sqrt(S D), S - D): the same angle, one square root). gimbal's own lane-independent
//   SIMD atan2. No asin of a clamped matrix entry, so the rebuilt rotation stays within rounding
//   at and near gimbal lock. Matrices go through Shepperd's quaternion first (not normalised: the
//   method is homogeneous).
// - Gimbal lock: an element is "in lock" when its middle angle is within
//   euler_options::lock_threshold of a singular value (+-pi/2 for Tait-Bryan, 0 or pi for proper
//   Euler); there only the sum or the difference of the outer angles is determined, and
//   euler_options::policy says how it is split. Near lock (distance d to the singular value) the
//   outer angles themselves are ill-conditioned: an input error e moves them by about e / d,
//   while the rotation they rebuild stays within rounding.
// - lock: an empty span (not wanted), or one byte per element: lock_flag::none, lock_flag::gimbal
//   or lock_flag::not_a_rotation (the input is not a rotation by quaternion.hpp's rule, or has a
//   NaN or +-Inf; all three angles are NaN then).
// - Accuracy (tests/test_decompose.cpp, every target, against gimbal::reference): the rotation
//   rebuilt from the returned angles is within 2e-6 (float) / 1e-13 (double) per matrix entry of
//   the input's rotation, everywhere with lock_policy::exact and outside the lock window with every
//   policy; inside the window, with a zeroing policy, within those plus 2.5 * lock_threshold.
//   Outside the window the angles agree with scipy's within 1e-5 (float) / 1e-10 (double) mod 2 pi
//   on scipy's own vectors (tests/data/decompose_*.txt).
// - Spans of one size n, validated before anything is written (as in quaternion.hpp); outputs
//   must not overlap inputs or each other. Bit-identical for every thread count and alignment.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <type_traits>

#include "gimbal/convention.hpp"
#include "gimbal/exec.hpp"
#include "gimbal/quaternion.hpp"
#include "gimbal/soa.hpp"

namespace gimbal {

// How the free angle is split where an element is in gimbal lock.
enum class lock_policy : std::uint8_t {
  zero_third,  // the third angle is 0 and the first takes the whole free angle (scipy's choice)
  zero_first,  // the first angle is 0, the third takes it
  exact,       // no zeroing: the half-angle formulas' own split; the rebuilt rotation stays within
               // rounding inside the window too
};

// Values of the lock span.
struct lock_flag {
  static constexpr std::uint8_t none = 0;
  static constexpr std::uint8_t gimbal = 1;          // middle angle within lock_threshold of lock
  static constexpr std::uint8_t not_a_rotation = 2;  // invalid input: NaN angles
};

// The default lock threshold in radians: 1e-7 for double (scipy's), 1e-4 for float, where the
// outer angles' conditioning (float's input error 6e-8 over the distance to lock) and the rotation
// error that zeroing costs (2 * threshold) are of the same order (tests/test_decompose.cpp,
// LockWindowErrorCurve, prints the measured curve).
template <real T>
constexpr double default_lock_threshold() noexcept {
  return sizeof(T) == 4 ? 1e-4 : 1e-7;
}

struct euler_options {
  // Radians, in [0, pi/4]; empty: default_lock_threshold<T>(). Anything else is
  // std::invalid_argument.
  std::optional<double> lock_threshold = std::nullopt;
  lock_policy policy = lock_policy::zero_third;
};

// Angles (a[i], b[i], c[i]) in convention conv of rotation matrix m[i] (9 row-major planes, as
// euler_to_matrix writes them), for every i; see above for ranges, lock and accuracy.
template <real T>
void matrix_to_euler(const convention& conv, matrix_planes<const T> m, std::span<std::type_identity_t<T>> a,
                     std::span<std::type_identity_t<T>> b, std::span<std::type_identity_t<T>> c,
                     std::span<std::uint8_t> lock, const euler_options& options = {}, const exec& run = {});

// The same from quaternions (x, y, z, w planes; either sign, need not be exactly unit: see
// quaternion.hpp's tolerance).
template <real T>
void quat_to_euler(const convention& conv, quat_planes<const T> q, std::span<std::type_identity_t<T>> a,
                   std::span<std::type_identity_t<T>> b, std::span<std::type_identity_t<T>> c,
                   std::span<std::uint8_t> lock, const euler_options& options = {}, const exec& run = {});

// Angles in convention `from` to the angles of the same rotations in convention `to`, with `to`'s
// lock mask: through quaternions in blocks that stay in the L1 cache (one pass over memory, no
// intermediate arrays). Inputs as euler_to_quat (NaN/Inf angles: NaN outputs, not_a_rotation).
// Outputs may not overlap the inputs (use a copy for in-place conversion).
template <real T>
void convert_euler(const convention& from, const convention& to, std::span<const std::type_identity_t<T>> a,
                   std::span<const std::type_identity_t<T>> b, std::span<const std::type_identity_t<T>> c,
                   std::span<std::type_identity_t<T>> a_out, std::span<std::type_identity_t<T>> b_out,
                   std::span<std::type_identity_t<T>> c_out, std::span<std::uint8_t> lock,
                   const euler_options& options = {}, const exec& run = {});

// Makes a time series of Euler triples in convention conv continuous, in place: sample 0 is kept
// as given, and each later sample is replaced by the equivalent triple (the same rotation) nearest
// to the previous output in the Euclidean distance of the triples, among:
//   - the triple and its other branch, (a + pi, pi - b, c + pi) for Tait-Bryan sequences and
//     (a + pi, -b, c + pi) for proper Euler ones,
//   - each of their angles shifted by any multiple of 2 pi,
//   - and, where the sample is within `lock_threshold` of gimbal lock (there only a + c or a - c
//     is determined), every split of the free angle: the one that continues the previous sample
//     (the determined combination kept, the change shared equally by a and c).
// Guarantee: every output triple gives its input's rotation (within 1e-6 (float) / 1e-13 (double)
// per matrix entry), so consecutive outputs differ by the true angular step plus rounding wherever
// the sequence is continuous at all; outputs are not wrapped to the ranges above. NaN/Inf samples
// are kept as they are and the next finite sample continues from the last finite one.
// Serial by nature (each sample depends on the one before); about 10 ns per sample.
// a, b and c must have one size and must not overlap.
template <real T>
void unwrap_euler(const convention& conv, std::span<T> a, std::span<T> b, std::span<T> c,
                  const euler_options& options = {});

#define GIMBAL_DECOMPOSE_EXTERN(T)                                                                                  \
  extern template void matrix_to_euler<T>(const convention&, matrix_planes<const T>, std::span<T>, std::span<T>,   \
                                          std::span<T>, std::span<std::uint8_t>, const euler_options&, const exec&); \
  extern template void quat_to_euler<T>(const convention&, quat_planes<const T>, std::span<T>, std::span<T>,       \
                                        std::span<T>, std::span<std::uint8_t>, const euler_options&, const exec&);   \
  extern template void convert_euler<T>(const convention&, const convention&, std::span<const T>,                  \
                                        std::span<const T>, std::span<const T>, std::span<T>, std::span<T>,         \
                                        std::span<T>, std::span<std::uint8_t>, const euler_options&, const exec&);  \
  extern template void unwrap_euler<T>(const convention&, std::span<T>, std::span<T>, std::span<T>,                \
                                       const euler_options&);
GIMBAL_DECOMPOSE_EXTERN(float)
GIMBAL_DECOMPOSE_EXTERN(double)
#undef GIMBAL_DECOMPOSE_EXTERN

}  // namespace gimbal
