// Batch sine and cosine: the lane-independent SIMD sincos that gimbal's kernels use, over arrays.
#pragma once

#include <span>
#include <type_traits>

#include "gimbal/exec.hpp"
#include "gimbal/soa.hpp"

namespace gimbal {

// sin_out[i] = sin(x[i]), cos_out[i] = cos(x[i]), x in radians.
// - Accuracy over every finite x, measured (tests/accuracy; README "Accuracy"), in ulps of the
//   result from the exact value:
//     float, all 2^32 inputs:  avx2/avx512 max 1.56 ulp (sin 1.552, cos 1.554); sse2 (no FMA)
//                              max 1.58 ulp (sin 1.576, cos 1.576).
//     double, against MPFR (random, near multiples of pi/2, results just under 1/2, the hardest
//     reduction cases, huge):  avx2/avx512 max 1.48 ulp (sin 1.466, cos 1.480); sse2 max 1.49.
//     double, 4e8 random |x| <= 2^20 against sinl/cosl: sse2 max 1.52 ulp, avx2/avx512 1.51.
//   The bound the tests enforce on every target: 1.6 ulp (scalar is libm: under 1 ulp).
//   The goal of 1 ulp is not reached: the reduced argument and the polynomial each add about
//   half an ulp.
// - NaN and +-Inf give NaN in both outputs. A lane's result depends only on its own value.
// - Spans of equal size, non-null when non-empty; outputs must not overlap x or each other:
//   otherwise std::invalid_argument before anything is written.
template <real T>
void sincos(std::span<const std::type_identity_t<T>> x, std::span<T> sin_out, std::span<T> cos_out,
            const exec& options = {});

extern template void sincos<float>(std::span<const float>, std::span<float>, std::span<float>, const exec&);
extern template void sincos<double>(std::span<const double>, std::span<double>, std::span<double>, const exec&);

}  // namespace gimbal
