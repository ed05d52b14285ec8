// Unit quaternions for whole batches: from Euler angles, to and from rotation matrices.
//
// Common to every call below:
// - A quaternion is Hamilton's (i j = k), unit, in four planes in the order x, y, z, w (scalar
//   last, as scipy, ROS, Unity and glTF store it): quat_planes<T>{x, y, z, w}. It represents the
//   active rotation v' = q v q* = R v for column vectors, the same R as euler_to_matrix's.
// - Canonical sign: every quaternion gimbal writes has w >= 0, and where w == 0 the first non-zero
//   of x, y, z is positive (q and -q are the same rotation; this picks one, as scipy's
//   canonical=True does). w == 0 is written as +0.
// - Inputs that are not rotations: a quaternion whose norm differs from 1 by more than
//   rotation_tolerance, or a matrix with an entry of R^T R - I larger than rotation_tolerance in
//   magnitude (or det R <= 0), gives NaN in all of that element's outputs, and nothing else.
//   Within the tolerance, a quaternion is normalised and a matrix is taken as the rotation of its
//   normalised Shepperd quaternion (matrix_to_quat below): within O(residual) of the nearest
//   rotation, and that exactly for a rotation. The same rule, with its own constant, for float and
//   double, because it is a statement about the data (a float quaternion widened to double is as
//   valid as it was).
// - NaN or +-Inf in an element's inputs gives NaN in that element's outputs only.
// - Every argument is checked before anything is written: spans of one size n (any n >= 0, no
//   alignment needed), non-null when non-empty; no output may overlap an input or another output.
//   Otherwise std::invalid_argument naming the function, the argument and the sizes.
// - Results are the same bit for bit for every thread count, alignment and position in the batch;
//   targets differ from each other within the bounds stated. exec: threads and target (exec.hpp).
#pragma once

#include <array>
#include <span>
#include <type_traits>

#include "gimbal/convention.hpp"
#include "gimbal/exec.hpp"
#include "gimbal/soa.hpp"

namespace gimbal {

// Four planes of quaternions: q[0] = x, q[1] = y, q[2] = z, q[3] = w (see above).
// quat_buffer<T>::planes() gives one; for inputs, const_planes(buffer.planes()) (points.hpp) or
// std::as_const(buffer).planes().
template <class T>
using quat_planes = std::array<std::span<T>, 4>;

// Four aligned planes: a batch of quaternions (see soa_buffer in soa.hpp).
template <class T>
using quat_buffer = soa_buffer<T, 4>;

// The tolerance on |norm(q) - 1| and on the entries of R^T R - I above which an input is not a
// rotation (for float and double).
inline constexpr double rotation_tolerance = 1e-4;

// q = R(conv, a[i], b[i], c[i]) as a unit quaternion, for every i: the product of the three axis
// quaternions (cos(t/2), sin(t/2) axis) in the convention's order, canonical sign.
// - conv and the angles (radians, in the order of the sequence's letters) as euler_to_matrix.
// - Accuracy, every finite angle: each component within 7.5e-7 (float) / 1.4e-15 (double) of the
//   exact quaternion: 3 d + 3 u, where d = 1.6 ulp relative (1.6 * 2^-23 / 2^-52) is sincos's
//   bound for each of the three half-angle factors and u = 2^-24 / 2^-53 the rounding of the two
//   products and the sum (the two terms of a component weigh at most 1 together). Errors of the
//   same sign do add up: 2.1e-7 seen in float on sse2 (tests/test_quaternion.cpp
//   EulerToQuatErrorsAddUpWithinTheBound, found by fuzzing); the median error is 4e-8.
// - Streaming: only with an explicit exec::streaming_min_bytes (the default never streams: it was
//   measured slower here, the kernel being compute-bound); the bits are the same either way.
template <real T>
void euler_to_quat(const convention& conv, std::span<const std::type_identity_t<T>> a,
                   std::span<const std::type_identity_t<T>> b, std::span<const std::type_identity_t<T>> c,
                   quat_planes<T> out, const exec& options = {});

// out = R(q[i]) for every i, row-major in 9 planes as euler_to_matrix writes them:
//   R = I + 2 w [v]x + 2 [v]x^2 for the normalised q = (v, w).
// - q need not be canonical (q and -q give the same R). Not a rotation (see above): NaN matrix.
// - Accuracy: entries within 1e-6 (float) / 2e-15 (double) of R of the exact normalised q.
template <real T>
void quat_to_matrix(quat_planes<const T> q, matrix_planes<std::type_identity_t<T>> out, const exec& options = {});

// out = the unit quaternion of rotation matrix m[i], canonical sign, for every i.
// - Shepperd's method (J. Guidance and Control 1(3), 1978; as in Markley, J. Guidance 31(2), 2008):
//   the largest of 4w^2, 4x^2, 4y^2, 4z^2 (from the trace and the diagonal) gives one component
//   by a square root, the off-diagonal sums and differences the other three; chosen per element
//   with masks, no branches. Exact for 180-degree rotations (w = 0 from the antisymmetric part).
// - Not a rotation (see above): NaN quaternion. Within the tolerance: Shepperd's quaternion of m,
//   normalised.
// - Accuracy, for rotations: components within 2e-7 (float) / 1e-15 (double) of the exact
//   quaternion of the given (rounded) m.
template <real T>
void matrix_to_quat(matrix_planes<const T> m, quat_planes<std::type_identity_t<T>> out, const exec& options = {});

#define GIMBAL_QUATERNION_EXTERN(T)                                                                                 \
  extern template void euler_to_quat<T>(const convention&, std::span<const T>, std::span<const T>,                  \
                                        std::span<const T>, quat_planes<T>, const exec&);                           \
  extern template void quat_to_matrix<T>(quat_planes<const T>, matrix_planes<T>, const exec&);                      \
  extern template void matrix_to_quat<T>(matrix_planes<const T>, quat_planes<T>, const exec&);
GIMBAL_QUATERNION_EXTERN(float)
GIMBAL_QUATERNION_EXTERN(double)
#undef GIMBAL_QUATERNION_EXTERN

}  // namespace gimbal
