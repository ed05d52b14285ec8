// Helpers shared by tests/test_points*.cpp: random rotations and points, the double reference for
// applying them, the accuracy bound of include/gimbal/points.hpp, unaligned packed buffers.
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <random>
#include <span>
#include <type_traits>
#include <vector>

#include "gimbal/points.hpp"
#include "gimbal/reference.hpp"
#include "support.hpp"

namespace gimbal::test {

// The bound points.hpp states for one rotation applied to a point: per component, relative to
// |p| + |t|.
template <class T>
constexpr double point_tolerance() noexcept {
  return std::is_same_v<T, float> ? 2e-7 : 5e-16;
}
// The fused (angles -> points) bound of points.hpp, relative to |p|.
template <class T>
constexpr double fused_tolerance() noexcept {
  return std::is_same_v<T, float> ? 2e-6 : 4e-14;
}

inline constexpr std::size_t never_stream = static_cast<std::size_t>(-1);

// A rotation from random angles, rounded to T (row-major).
template <class T>
std::array<T, 9> random_rotation(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  const reference::matrix3 m = reference::euler_to_matrix(yaw_pitch_roll, angle(rng), angle(rng), angle(rng));
  std::array<T, 9> out;
  for (int e = 0; e < 9; ++e) out[e] = static_cast<T>(m[e]);
  return out;
}

// n points, packed xyz, coordinates of mixed magnitudes (1e-3 .. 1e4, and some exact zeros).
template <class T>
std::vector<T> random_points(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> decade(-3, 4);
  std::vector<T> out(3 * n);
  for (auto& v : out) v = (rng() % 17 == 0) ? T(0) : static_cast<T>(unit(rng) * std::pow(10.0, decade(rng)));
  return out;
}

// m p + t in double.
inline std::array<double, 3> apply(const std::array<double, 9>& m, const std::array<double, 3>& t, double x,
                                   double y, double z) {
  std::array<double, 3> out;
  for (int row = 0; row < 3; ++row) out[row] = m[3 * row] * x + m[3 * row + 1] * y + m[3 * row + 2] * z + t[row];
  return out;
}

template <class T, std::size_t N>
std::array<double, N> widen(const std::array<T, N>& v) {
  std::array<double, N> out;
  for (std::size_t k = 0; k < N; ++k) out[k] = v[k];
  return out;
}

// Checks one output point against the reference: within tolerance * (|p| + |t|) per component, or
// all NaN when `expect_nan`.
template <class T>
::testing::AssertionResult near_point(const std::array<double, 3>& expected, T x, T y, T z, double scale,
                                      double tolerance, bool expect_nan = false) {
  const T got[3] = {x, y, z};
  for (int k = 0; k < 3; ++k) {
    if (expect_nan) {
      if (!std::isnan(got[k])) return ::testing::AssertionFailure() << "component " << k << " is " << got[k] << ", not NaN";
      continue;
    }
    const double err = std::abs(static_cast<double>(got[k]) - expected[k]);
    if (!(err <= tolerance * scale))
      return ::testing::AssertionFailure() << "component " << k << ": got " << got[k] << ", expected " << expected[k]
                                           << ", error " << err << " > " << tolerance << " * " << scale;
  }
  return ::testing::AssertionSuccess();
}

inline double norm3(double x, double y, double z) { return std::sqrt(x * x + y * y + z * z); }

// A packed buffer of 3n values starting `offset` elements past a 64-byte boundary (0 = aligned).
template <class T>
class offset_packed {
 public:
  offset_packed(std::size_t n, std::size_t offset, T fill = T(0)) : buffer_(3 * n + offset + 16), n_(n), offset_(offset) {
    for (T& v : buffer_[0]) v = fill;
  }
  std::span<T> span() noexcept { return buffer_[0].subspan(offset_, 3 * n_); }
  std::span<const T> span() const noexcept { return buffer_[0].subspan(offset_, 3 * n_); }
  void assign(const std::vector<T>& values) {
    auto s = span();
    for (std::size_t i = 0; i < s.size(); ++i) s[i] = values[i];
  }

 private:
  soa_buffer<T, 1> buffer_;
  std::size_t n_, offset_;
};

// Sizes that hit every tail for vector width w, and a few chunks of the thread grid.
inline std::vector<std::size_t> tail_sizes(std::size_t w) {
  std::vector<std::size_t> s = {0, 1, 2, 3, w - 1, w, w + 1, 2 * w + 3, 3 * w - 1, 100, 1000};
  return s;
}
inline constexpr std::size_t large_size = 3 * 8192 + 37;  // several chunks of parallel.hpp's grid, and a tail

}  // namespace gimbal::test
