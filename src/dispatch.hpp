// Internal: which kernel table a call runs on.
#pragma once

#include "gimbal/convention.hpp"
#include "gimbal/exec.hpp"
#include "kernels/table.hpp"

namespace gimbal::detail {

// The table for exec::target: the active one for `automatic`, else the named one if this CPU runs
// it; throws std::invalid_argument otherwise (and for a bad GIMBAL_TARGET).
const kernel_table& select_table(simd_target requested);

// The target of the last table select_table returned on this thread (scalar before any): lets tests
// check that a forced target is the one that ran.
simd_target last_selected_target() noexcept;

// Index of an intrinsic convention in sequence_axes.
int sequence_index(const convention& intrinsic_conv) noexcept;

// exec::streaming_min_bytes resolved against the process default.
std::size_t streaming_threshold(const exec& options);

}  // namespace gimbal::detail
