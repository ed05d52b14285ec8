// The scalar reference: plain double-precision code written straight from the elementary matrices.
// It is the oracle every kernel is tested against, and is public so that users can check theirs.
#pragma once

#include <array>

#include "gimbal/convention.hpp"

namespace gimbal::reference {

using matrix3 = std::array<double, 9>;  // row-major: m[3*row + col]

// The elementary rotation about one axis by `angle` radians (active, right-handed):
//   Rx = [1 0 0; 0 c -s; 0 s c], Ry = [c 0 s; 0 1 0; -s 0 c], Rz = [c -s 0; s c 0; 0 0 1].
matrix3 axis_rotation(axis about, double angle);

// Plain 3x3 product m * n.
matrix3 multiply(const matrix3& m, const matrix3& n);

// R for convention `conv` and angles (a, b, c) in the sequence's order (see convention.hpp):
// intrinsic "PQR" gives R_P(a) R_Q(b) R_R(c), extrinsic "pqr" gives R_r(c) R_q(b) R_p(a), computed
// as those literal products. A NaN or infinite angle gives a matrix of 9 NaN.
matrix3 euler_to_matrix(const convention& conv, double a, double b, double c);

}  // namespace gimbal::reference
