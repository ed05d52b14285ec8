// Shared test helpers: the targets this CPU runs, parameterised fixtures, tolerances.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "gimbal/exec.hpp"

namespace gimbal::test {

// Every compiled target this CPU supports (scalar included), as in Highway's hwy_gtest.h.
inline std::vector<simd_target> supported_targets() {
  std::vector<simd_target> out;
  for (simd_target t : compiled_targets())
    if (target_supported(t)) out.push_back(t);
  return out;
}

// Only the SIMD ones.
inline std::vector<simd_target> simd_targets() {
  std::vector<simd_target> out;
  for (simd_target t : supported_targets())
    if (t != simd_target::scalar) out.push_back(t);
  return out;
}

// For INSTANTIATE_TEST_SUITE_P(..., testing::ValuesIn(supported_targets()), target_param_name).
inline std::string target_param_name(const testing::TestParamInfo<simd_target>& info) {
  return std::string(target_name(info.param));
}

}  // namespace gimbal::test
