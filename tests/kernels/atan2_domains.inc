// Included by atan2_domains_<target>.cpp, each compiled with its target's flags (tests/CMakeLists.txt),
// with GIMBAL_CHECK_ARCH the xsimd architecture the library's table uses for that target and
// GIMBAL_CHECK_NAME the function's name.
//
// The claim checked (src/kernels/atan2.hpp): kernels::atan2 in the domains finite,
// finite_x_nonnegative and finite_y_nonnegative gives the general path's bits for every input of
// that domain. Inputs: every pair of a list of special magnitudes (zeros of both signs, the
// smallest subnormal, subnormals, the smallest normal, values around 1, pi, huge and the largest
// finite) with both signs, pairs of equal magnitude, and random pairs of every magnitude, in float
// and double. Returns the number of pairs whose bits differ; `checked` gets the number compared.
#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "kernels/atan2.hpp"

namespace gimbal::kernel_checks {
namespace {

template <class T>
std::vector<T> special_values() {
  using L = std::numeric_limits<T>;
  std::vector<T> v = {T(0), L::denorm_min(), 3 * L::denorm_min(), L::min() / 3, L::min(), T(1e-30), T(1e-10),
                      T(0.25), T(0.5), T(1) - L::epsilon() / 2, T(1), T(1) + L::epsilon(), T(2), T(3.14159265358979),
                      T(1e10), T(1e30), L::max() / 2, L::max()};
  const std::size_t n = v.size();
  for (std::size_t i = 0; i < n; ++i) v.push_back(-v[i]);
  return v;
}

template <class T, class A>
std::size_t mismatches(std::size_t& checked) {
  using B = kernels::batch<T, A>;
  using kernels::atan2_domain;
  constexpr std::size_t W = B::size;
  std::vector<T> ys, xs;
  const std::vector<T> special = special_values<T>();
  for (T y : special)
    for (T x : special) ys.push_back(y), xs.push_back(x);
  std::mt19937_64 rng(42);
  using bits_t = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;
  constexpr bits_t finite_mask = sizeof(T) == 4 ? 0x7f7fffffu : 0x7fefffffffffffffu;
  for (int k = 0; k < 200000; ++k) {
    // Random bit patterns with the exponent kept below infinity's: every magnitude and sign.
    const T y = std::bit_cast<T>(static_cast<bits_t>(rng() & (finite_mask | (bits_t{1} << (8 * sizeof(T) - 1)))));
    const T x = std::bit_cast<T>(static_cast<bits_t>(rng() & (finite_mask | (bits_t{1} << (8 * sizeof(T) - 1)))));
    ys.push_back(y), xs.push_back(x);
    ys.push_back(x < 0 ? -x : x), xs.push_back(x);  // equal magnitudes
  }
  while (ys.size() % W) ys.push_back(T(0)), xs.push_back(T(1));
  std::size_t bad = 0;
  alignas(64) T general[W], finite[W], x_nonneg[W], y_nonneg[W], lx[W], ly[W];
  for (std::size_t i = 0; i < ys.size(); i += W) {
    for (std::size_t k = 0; k < W; ++k) ly[k] = ys[i + k], lx[k] = xs[i + k];
    const B y = B::load_aligned(ly), x = B::load_aligned(lx);
    kernels::atan2<T, A>(y, x).store_aligned(general);
    kernels::atan2<T, A, atan2_domain::finite>(y, x).store_aligned(finite);
    // The sign-restricted domains on |x| resp. |y| (their general-path bits computed on the same).
    alignas(64) T gx[W], gy[W];
    kernels::atan2<T, A>(y, xsimd::abs(x)).store_aligned(gx);
    kernels::atan2<T, A, atan2_domain::finite_x_nonnegative>(y, xsimd::abs(x)).store_aligned(x_nonneg);
    kernels::atan2<T, A>(xsimd::abs(y), x).store_aligned(gy);
    kernels::atan2<T, A, atan2_domain::finite_y_nonnegative>(xsimd::abs(y), x).store_aligned(y_nonneg);
    for (std::size_t k = 0; k < W; ++k) {
      bad += std::bit_cast<bits_t>(general[k]) != std::bit_cast<bits_t>(finite[k]);
      bad += std::bit_cast<bits_t>(gx[k]) != std::bit_cast<bits_t>(x_nonneg[k]);
      bad += std::bit_cast<bits_t>(gy[k]) != std::bit_cast<bits_t>(y_nonneg[k]);
    }
    checked += 3 * W;
  }
  return bad;
}

}  // namespace

std::size_t GIMBAL_CHECK_NAME(std::size_t& checked) {
  checked = 0;
  return mismatches<float, GIMBAL_CHECK_ARCH>(checked) + mismatches<double, GIMBAL_CHECK_ARCH>(checked);
}

}  // namespace gimbal::kernel_checks
