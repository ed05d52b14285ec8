// Batch sine and cosine: the lane-independent SIMD sincos that gimbal's kernels use, over arrays.
#pragma once

#include <span>
#include <type_traits>

#include "gimbal/exec.hpp"
#include "gimbal/soa.hpp"

namespace gimbal {

// sin_out[i] = sin(x[i]), cos_out[i] = cos(x[i]), x in radians.
// - Accuracy over every finite x (exhaustively over all floats; see README "Accuracy" for the
//   measured figures): float within 2 ulp, double within 2 ulp (tests/accuracy).
// - NaN and +-Inf give NaN in both outputs. A lane's result depends only on its own value.
// - Spans of equal size, non-null when non-empty; outputs must not overlap x or each other:
//   otherwise std::invalid_argument before anything is written.
template <real T>
void sincos(std::span<const std::type_identity_t<T>> x, std::span<T> sin_out, std::span<T> cos_out,
            const exec& options = {});

extern template void sincos<float>(std::span<const float>, std::span<float>, std::span<float>, const exec&);
extern template void sincos<double>(std::span<const double>, std::span<double>, std::span<double>, const exec&);

}  // namespace gimbal
