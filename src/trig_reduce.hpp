// Exact argument reduction modulo pi/2 for any double (Payne-Hanek), used by the SIMD sincos for the
// rare lanes beyond its Cody-Waite range. Compiled once, with baseline flags (not in a target TU).
#pragma once

namespace gimbal::detail {

struct reduced_angle {
  double r;      // x - quadrant * pi/2 - 2*pi*n, |r| <= pi/4 (slightly more at the boundary)
  int quadrant;  // 0..3
};

// For finite x: r accurate to about 1 ulp. For NaN or +-Inf: r is NaN.
reduced_angle reduce_half_pi(double x) noexcept;

}  // namespace gimbal::detail
