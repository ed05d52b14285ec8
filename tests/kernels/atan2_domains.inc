// Included by atan2_domains_<target>.cpp, each compiled with its target's flags (tests/CMakeLists.txt),
// with GIMBAL_CHECK_ARCH the xsimd architecture the library's table uses for that target and
// GIMBAL_CHECK_NAME the function's name.
//
// The claim checked (src/kernels/atan2.hpp): kernels::atan2 in the domains finite,
// finite_x_nonnegative and finite_y_nonnegative gives the general path's bits for every input of
// that domain. Inputs: every pair of a list of special magnitudes (zeros of both signs, the
// smallest subnormal, subnormals, the smallest normal, values around 1, pi, huge and the largest
// finite) with both signs, then random bit patterns of every finite magnitude and sign, each also
// paired with an equal magnitude; float and double. Returns the number of lanes whose bits differ;
// `checked` gets the number compared.
//
// Compiled with target flags, so nothing here may instantiate a template that other translation
// units also instantiate without them (std::vector, <random>, ...: the linker keeps one copy of
// each, maybe this one, see tests/odr): only xsimd's and gimbal's per-architecture templates, and
// local arrays and functions with internal linkage.
#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "kernels/atan2.hpp"

namespace gimbal::kernel_checks {
namespace {

std::uint64_t next_random(std::uint64_t& state) noexcept {  // xorshift64*
  state ^= state >> 12;
  state ^= state << 25;
  state ^= state >> 27;
  return state * 0x2545F4914F6CDD1Dull;
}

template <class T, class A>
std::size_t mismatches(std::size_t& checked) noexcept {
  using B = kernels::batch<T, A>;
  using kernels::atan2_domain;
  using L = std::numeric_limits<T>;
  using bits_t = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;
  constexpr std::size_t W = B::size;
  constexpr int specials = 18;
  const T magnitudes[specials] = {T(0),       L::denorm_min(), 3 * L::denorm_min(), L::min() / 3, L::min(), T(1e-30),
                                  T(1e-10),   T(0.25),         T(0.5),              T(1) - L::epsilon() / 2, T(1),
                                  T(1) + L::epsilon(), T(2),   T(3.14159265358979), T(1e10), T(1e30), L::max() / 2,
                                  L::max()};
  constexpr int signed_count = 2 * specials;
  auto special = [&](int k) { return k < specials ? magnitudes[k] : -magnitudes[k - specials]; };
  constexpr bits_t sign = bits_t{1} << (8 * sizeof(T) - 1);
  constexpr bits_t largest = std::bit_cast<bits_t>(L::max());
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  auto random_finite = [&]() {
    bits_t b = static_cast<bits_t>(next_random(state));
    if ((b & ~sign) > largest) b = (b & sign) | (b & largest & ~(bits_t{1} << (8 * sizeof(T) - 2)));  // below infinity
    return std::bit_cast<T>(b);
  };
  std::size_t bad = 0;
  alignas(64) T ly[W], lx[W], general[W], finite[W], gx[W], x_nonneg[W], gy[W], y_nonneg[W];
  auto compare = [&]() {
    const B y = B::load_aligned(ly), x = B::load_aligned(lx);
    kernels::atan2<T, A>(y, x).store_aligned(general);
    kernels::atan2<T, A, atan2_domain::finite>(y, x).store_aligned(finite);
    // The sign-restricted domains on |x| resp. |y| (+0 for -0), against the general path on the same.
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
  };
  std::size_t lane = 0;
  for (int i = 0; i < signed_count; ++i)
    for (int j = 0; j < signed_count; ++j) {
      ly[lane] = special(i), lx[lane] = special(j);
      if (++lane == W) compare(), lane = 0;
    }
  for (int k = 0; k < 400000; ++k) {
    const T x = random_finite();
    ly[lane] = (k & 1) ? (x < 0 ? -x : x) : random_finite(), lx[lane] = x;  // odd k: |y| == |x|
    if (++lane == W) compare(), lane = 0;
  }
  if (lane) {
    for (; lane < W; ++lane) ly[lane] = T(0), lx[lane] = T(1);
    compare();
  }
  return bad;
}

}  // namespace

std::size_t GIMBAL_CHECK_NAME(std::size_t& checked) {
  checked = 0;
  return mismatches<float, GIMBAL_CHECK_ARCH>(checked) + mismatches<double, GIMBAL_CHECK_ARCH>(checked);
}

}  // namespace gimbal::kernel_checks
