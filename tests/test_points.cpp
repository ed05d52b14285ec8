// One rotation or rigid transform for N points (packed xyz and SoA), one matrix per point, and the
// fused angles -> points kernels, on every target this CPU runs, in float and double, against a
// double reference: sizes hitting every tail, unaligned spans, in place, streaming stores, thread
// counts, non-finite input and every argument check. Bounds are those of include/gimbal/points.hpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "gimbal/matrix.hpp"
#include "gimbal/points.hpp"
#include "gimbal/reference.hpp"
#include "support.hpp"
#include "test_points_support.hpp"

namespace gimbal {
namespace {

using test::near_point;
using test::never_stream;
using test::offset_packed;
using test::precision;
using test::target_and_type;
using test::with_type;

class Points : public ::testing::TestWithParam<target_and_type> {};

INSTANTIATE_TEST_SUITE_P(AllTargets, Points, ::testing::ValuesIn(test::supported_targets_and_types()),
                         test::target_and_type_name);

template <class T>
bool same_bits(std::span<const T> x, std::span<const T> y) {
  return x.size() == y.size() && (x.empty() || std::memcmp(x.data(), y.data(), x.size_bytes()) == 0);
}

// rotate_packed / transform_packed: every size and alignment, against the reference; in place gives
// the same bits; streaming gives the same bits.
TEST_P(Points, PackedMatchesReference) {
  const simd_target target = GetParam().target;
  with_type(GetParam().type, [&]<class T>() {
    const auto R = test::random_rotation<T>(1);
    const std::array<T, 3> t = {T(1.5), T(-20), T(300)};
    std::vector<std::size_t> sizes = test::tail_sizes(test::width_of<T>(target));
    sizes.push_back(test::large_size);
    for (const bool translate : {false, true}) {
      for (const std::size_t n : sizes) {
        for (const std::size_t offset : {0u, 1u, 5u}) {
          const auto points = test::random_points<T>(n, n + 7);
          offset_packed<T> in(n, offset), out(n, (offset * 2) % 7, std::numeric_limits<T>::quiet_NaN());
          in.assign(points);
          const exec options{.threads = 0, .target = target, .streaming_min_bytes = never_stream};
          if (translate) transform_packed(R, t, in.span(), out.span(), options);
          else rotate_packed(R, in.span(), out.span(), options);
          const auto m = test::widen(R);
          const std::array<double, 3> tt = translate ? test::widen(t) : std::array<double, 3>{};
          const double tnorm = test::norm3(tt[0], tt[1], tt[2]);
          auto o = out.span();
          for (std::size_t i = 0; i < n; ++i) {
            const double x = points[3 * i], y = points[3 * i + 1], z = points[3 * i + 2];
            ASSERT_TRUE(near_point<T>(test::apply(m, tt, x, y, z), o[3 * i], o[3 * i + 1], o[3 * i + 2],
                                      test::norm3(x, y, z) + tnorm, test::point_tolerance<T>()))
                << "point " << i << " of " << n << ", offset " << offset << ", translate " << translate;
          }
          // In place and streamed: the same bits.
          offset_packed<T> inplace(n, offset);
          inplace.assign(points);
          exec streamed = options;
          streamed.streaming_min_bytes = 0;
          if (translate) transform_packed(R, t, inplace.span(), inplace.span(), streamed);
          else rotate_packed(R, inplace.span(), inplace.span(), streamed);
          ASSERT_TRUE(same_bits<T>(inplace.span(), out.span())) << "n " << n << " offset " << offset;
        }
      }
    }
  });
}

// vec3_planes views of three offset planes.
template <class T>
vec3_planes<T> planes_of(test::offset_planes<T, 3>& p) {
  return {p[0], p[1], p[2]};
}
template <class T>
vec3_planes<const T> const_planes_of(test::offset_planes<T, 3>& p) {
  return {p[0], p[1], p[2]};
}

template <class T>
void assign_planes(test::offset_planes<T, 3>& dst, const std::vector<T>& packed) {
  for (std::size_t i = 0; i < dst.size(); ++i)
    for (std::size_t k = 0; k < 3; ++k) dst[k][i] = packed[3 * i + k];
}

TEST_P(Points, SoaMatchesReference) {
  const simd_target target = GetParam().target;
  with_type(GetParam().type, [&]<class T>() {
    const auto R = test::random_rotation<T>(2);
    const std::array<T, 3> t = {T(-4), T(0.25), T(1000)};
    std::vector<std::size_t> sizes = test::tail_sizes(test::width_of<T>(target));
    sizes.push_back(test::large_size);
    for (const bool translate : {false, true}) {
      for (const std::size_t n : sizes) {
        const auto points = test::random_points<T>(n, n + 11);
        test::offset_planes<T, 3> in(n, {0, 1, 3}), out(n, {2, 2, 5}, std::numeric_limits<T>::quiet_NaN());
        assign_planes(in, points);
        const exec options{.threads = 0, .target = target, .streaming_min_bytes = never_stream};
        if (translate) transform_soa(R, t, const_planes_of(in), planes_of(out), options);
        else rotate_soa(R, const_planes_of(in), planes_of(out), options);
        const auto m = test::widen(R);
        const std::array<double, 3> tt = translate ? test::widen(t) : std::array<double, 3>{};
        for (std::size_t i = 0; i < n; ++i) {
          const double x = points[3 * i], y = points[3 * i + 1], z = points[3 * i + 2];
          ASSERT_TRUE(near_point<T>(test::apply(m, tt, x, y, z), out[0][i], out[1][i], out[2][i],
                                    test::norm3(x, y, z) + test::norm3(tt[0], tt[1], tt[2]),
                                    test::point_tolerance<T>()))
              << "point " << i << " of " << n;
        }
        // In place (aligned planes, streamed): the same bits.
        test::offset_planes<T, 3> inplace(n, 0);
        assign_planes(inplace, points);
        exec streamed = options;
        streamed.streaming_min_bytes = 0;
        if (translate) transform_soa(R, t, const_planes_of(inplace), planes_of(inplace), streamed);
        else rotate_soa(R, const_planes_of(inplace), planes_of(inplace), streamed);
        for (std::size_t k = 0; k < 3; ++k)
          ASSERT_TRUE(same_bits<T>(std::as_const(inplace)[k], std::as_const(out)[k])) << "n " << n;
      }
    }
  });
}

// Matrices from random angles (rounded to T), one per point.
template <class T>
matrix_buffer<T> random_matrices(std::size_t n, std::uint64_t seed) {
  matrix_buffer<T> m(n);
  const auto t = test::random_triples<T>(yaw_pitch_roll, test::angle_range::ordinary, n, seed);
  for (std::size_t i = 0; i < n; ++i) {
    const auto r = reference::euler_to_matrix(yaw_pitch_roll, t.a[i], t.b[i], t.c[i]);
    for (int e = 0; e < 9; ++e) m[e][i] = static_cast<T>(r[e]);
  }
  return m;
}

TEST_P(Points, PerPointMatricesMatchReference) {
  const simd_target target = GetParam().target;
  with_type(GetParam().type, [&]<class T>() {
    std::vector<std::size_t> sizes = test::tail_sizes(test::width_of<T>(target));
    sizes.push_back(test::large_size);
    for (const std::size_t n : sizes) {
      const auto points = test::random_points<T>(n, n + 3);
      const matrix_buffer<T> mats = random_matrices<T>(n, n + 5);
      const exec options{.threads = 0, .target = target, .streaming_min_bytes = never_stream};
      offset_packed<T> in(n, 1), out(n, 2, std::numeric_limits<T>::quiet_NaN());
      in.assign(points);
      rotate_each_packed(mats.planes(), in.span(), out.span(), options);
      test::offset_planes<T, 3> pin(n, {1, 0, 2}), pout(n, {0, 3, 1});
      assign_planes(pin, points);
      rotate_each_soa(mats.planes(), const_planes_of(pin), planes_of(pout), options);
      auto o = out.span();
      for (std::size_t i = 0; i < n; ++i) {
        std::array<double, 9> m;
        for (int e = 0; e < 9; ++e) m[e] = mats[e][i];
        const double x = points[3 * i], y = points[3 * i + 1], z = points[3 * i + 2];
        const auto expected = test::apply(m, {}, x, y, z);
        ASSERT_TRUE(near_point<T>(expected, o[3 * i], o[3 * i + 1], o[3 * i + 2], test::norm3(x, y, z),
                                  test::point_tolerance<T>()))
            << "packed point " << i << " of " << n;
        for (std::size_t k = 0; k < 3; ++k) ASSERT_EQ(test::bits(pout[k][i]), test::bits(o[3 * i + k])) << i;
      }
      // In place, streamed.
      offset_packed<T> inplace(n, 0);
      inplace.assign(points);
      exec streamed = options;
      streamed.streaming_min_bytes = 0;
      rotate_each_packed(mats.planes(), inplace.span(), inplace.span(), streamed);
      ASSERT_TRUE(same_bits<T>(inplace.span(), out.span())) << n;
    }
  });
}

// rotate_euler for all 24 conventions, packed and SoA, against reference::euler_to_matrix applied
// in double; on SIMD targets also bit-identical to euler_to_matrix followed by rotate_each_packed.
TEST_P(Points, FusedEulerMatchesReference) {
  const simd_target target = GetParam().target;
  with_type(GetParam().type, [&]<class T>() {
    const std::size_t w = test::width_of<T>(target);
    for (const convention& conv : convention::all()) {
      for (const test::angle_range range : {test::angle_range::ordinary, test::angle_range::large}) {
        for (const std::size_t n : {std::size_t{1}, w + 1, 3 * w - 1, std::size_t{515}}) {
          const auto angles = test::random_triples<T>(conv, range, n, n * 31 + 1);
          const auto points = test::random_points<T>(n, n + 13);
          const exec options{.threads = 0, .target = target, .streaming_min_bytes = never_stream};
          offset_packed<T> in(n, 1), out(n, 0, std::numeric_limits<T>::quiet_NaN());
          in.assign(points);
          rotate_euler<T>(conv, angles.a, angles.b, angles.c, in.span(), out.span(), options);
          test::offset_planes<T, 3> pin(n, {0, 1, 2}), pout(n, {3, 0, 1});
          assign_planes(pin, points);
          rotate_euler<T>(conv, angles.a, angles.b, angles.c, const_planes_of(pin), planes_of(pout), options);
          auto o = out.span();
          for (std::size_t i = 0; i < n; ++i) {
            const auto m = reference::euler_to_matrix(conv, angles.a[i], angles.b[i], angles.c[i]);
            const double x = points[3 * i], y = points[3 * i + 1], z = points[3 * i + 2];
            ASSERT_TRUE(near_point<T>(test::apply(m, {}, x, y, z), o[3 * i], o[3 * i + 1], o[3 * i + 2],
                                      test::norm3(x, y, z), test::fused_tolerance<T>()))
                << conv.name() << " point " << i << " of " << n << " angles " << angles.a[i] << " " << angles.b[i]
                << " " << angles.c[i];
            for (std::size_t k = 0; k < 3; ++k) ASSERT_EQ(test::bits(pout[k][i]), test::bits(o[3 * i + k]));
          }
          if (target != simd_target::scalar) {
            matrix_buffer<T> mats(n);
            euler_to_matrix<T>(conv, angles.a, angles.b, angles.c, mats.planes(), options);
            offset_packed<T> two_step(n, 0);
            rotate_each_packed(std::as_const(mats).planes(), in.span(), two_step.span(), options);
            ASSERT_TRUE(same_bits<T>(two_step.span(), out.span())) << conv.name() << " n " << n;
          }
        }
      }
    }
  });
}

// Results do not depend on the thread count or on streaming: bit-identical for 1, 2 and all
// threads, over several chunks of the grid.
TEST_P(Points, ThreadCountAndStreamingDoNotChangeBits) {
  const simd_target target = GetParam().target;
  with_type(GetParam().type, [&]<class T>() {
    const std::size_t n = 5 * 8192 + 7;
    const auto R = test::random_rotation<T>(9);
    const std::array<T, 3> t = {T(3), T(2), T(1)};
    const auto points = test::random_points<T>(n, 99);
    const auto angles = test::random_triples<T>(yaw_pitch_roll, test::angle_range::hundred, n, 5);
    const matrix_buffer<T> mats = random_matrices<T>(n, 17);
    auto run_all = [&](std::size_t threads, std::size_t stream_bytes) {
      const exec options{.threads = threads, .target = target, .streaming_min_bytes = stream_bytes};
      std::vector<T> out(4 * 3 * n);
      std::span<T> o(out);
      transform_packed(R, t, std::span<const T>(points), o.subspan(0, 3 * n), options);
      rotate_each_packed(mats.planes(), std::span<const T>(points), o.subspan(3 * n, 3 * n), options);
      rotate_euler<T>(yaw_pitch_roll, angles.a, angles.b, angles.c, points, o.subspan(6 * n, 3 * n), options);
      std::vector<T> xs(n), ys(n), zs(n);
      for (std::size_t i = 0; i < n; ++i) xs[i] = points[3 * i], ys[i] = points[3 * i + 1], zs[i] = points[3 * i + 2];
      transform_soa(R, t, {xs, ys, zs}, {o.subspan(9 * n, n), o.subspan(10 * n, n), o.subspan(11 * n, n)}, options);
      return out;
    };
    const auto serial = run_all(1, never_stream);
    EXPECT_TRUE(serial == run_all(2, never_stream));
    EXPECT_TRUE(serial == run_all(0, never_stream));
    EXPECT_TRUE(serial == run_all(0, 0));
    EXPECT_TRUE(serial == run_all(2, 0));
  });
}

// A NaN or Inf in point i (or its matrix, or its angles) makes point i's outputs NaN and no other.
TEST_P(Points, NonFiniteInputPoisonsOnlyItsPoint) {
  const simd_target target = GetParam().target;
  with_type(GetParam().type, [&]<class T>() {
    const std::size_t n = 4 * test::width_of<T>(target) + 3;
    const auto R = test::random_rotation<T>(4);
    const T inf = std::numeric_limits<T>::infinity(), nan = std::numeric_limits<T>::quiet_NaN();
    auto points = test::random_points<T>(n, 8);
    const std::vector<std::pair<std::size_t, T>> bad = {{0, nan}, {4, inf}, {8, -inf}, {3 * (n - 1), inf}};
    for (const auto& [at, v] : bad) points[at] = v;
    std::vector<bool> poisoned(n, false);
    for (const auto& [at, v] : bad) poisoned[at / 3] = true;
    // A matrix entry and an angle: points 5 and 6.
    matrix_buffer<T> mats = random_matrices<T>(n, 3);
    mats[4][5] = inf;
    auto angles = test::random_triples<T>(yaw_pitch_roll, test::angle_range::ordinary, n, 2);
    angles.b[6] = nan;
    const exec options{.threads = 1, .target = target};
    std::vector<T> o1(3 * n), o2(3 * n), o3(3 * n);
    rotate_packed(R, std::span<const T>(points), std::span<T>(o1), options);
    rotate_each_packed(std::as_const(mats).planes(), std::span<const T>(points), std::span<T>(o2), options);
    rotate_euler<T>(yaw_pitch_roll, angles.a, angles.b, angles.c, points, o3, options);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t k = 0; k < 3; ++k) {
        EXPECT_EQ(std::isnan(o1[3 * i + k]), poisoned[i]) << "rotate_packed point " << i;
        EXPECT_EQ(std::isnan(o2[3 * i + k]), poisoned[i] || i == 5) << "rotate_each_packed point " << i;
        EXPECT_EQ(std::isnan(o3[3 * i + k]), poisoned[i] || i == 6) << "rotate_euler point " << i;
      }
    }
  });
}

// ---- argument checks: std::invalid_argument, outputs untouched ----

template <class F>
void expect_rejected(F&& call, const char* what_contains) {
  try {
    call();
    ADD_FAILURE() << "no exception; expected one mentioning \"" << what_contains << "\"";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(what_contains), std::string::npos) << e.what();
  }
}

TEST(PointsArguments, PackedRejectsBadSpansAndLeavesOutputUntouched) {
  const std::array<float, 9> R = test::random_rotation<float>(1);
  std::vector<float> in(30, 1.0f), out(30, 7.0f);
  const std::vector<float> untouched = out;
  expect_rejected([&] { rotate_packed(R, std::span<const float>(in).first(29), std::span<float>(out).first(29)); },
                  "multiple of 3");
  expect_rejected([&] { rotate_packed(R, std::span<const float>(in), std::span<float>(out).first(27)); }, "xyz_out");
  // Partial overlap (in place shifted by one point).
  expect_rejected([&] { rotate_packed(R, std::span<const float>(out).first(27), std::span<float>(out).subspan(3)); },
                  "overlap");
  std::array<float, 9> bad_r = R;
  bad_r[4] = std::numeric_limits<float>::quiet_NaN();
  expect_rejected([&] { rotate_packed(bad_r, std::span<const float>(in), std::span<float>(out)); }, "R[4]");
  expect_rejected(
      [&] {
        transform_packed(R, {0.0f, std::numeric_limits<float>::infinity(), 0.0f}, std::span<const float>(in),
                         std::span<float>(out));
      },
      "t[1]");
  EXPECT_EQ(out, untouched);
  // Both spellings compile and run: deduced from R, and explicit.
  rotate_packed(R, in, out);
  rotate_packed<float>(R, in, out);
  std::vector<double> one(3, 2.0);
  rotate_packed<double>({1, 0, 0, 0, 1, 0, 0, 0, 1}, one, one);
  EXPECT_EQ(one[1], 2.0);
}

TEST(PointsArguments, PlanesRejectBadSpans) {
  const std::array<double, 9> R = test::random_rotation<double>(1);
  std::vector<double> x(10, 1), y(10, 2), z(10, 3), u(10, 7), v(10, 7), w(10, 7), shortp(9, 7);
  const std::span<double> us(u), vs(v), ws(w);
  expect_rejected([&] { rotate_soa(R, {x, y, z}, {us, vs, std::span<double>(shortp)}); }, "out[2]");
  expect_rejected([&] { rotate_soa(R, {x, y, shortp}, {us, vs, ws}); }, "in[2]");
  expect_rejected([&] { rotate_soa(R, {x, y, z}, {us, us, ws}); }, "overlaps");
  expect_rejected([&] { rotate_soa(R, {u, y, z}, {us.subspan(1), vs.subspan(1), ws.subspan(1)}); }, "");
  EXPECT_TRUE(std::all_of(u.begin(), u.end(), [](double d) { return d == 7; }));
  // Exact aliasing of another coordinate's plane is allowed (a swap of x and y).
  std::vector<double> a(10, 1), b(10, 2), c(10, 3);
  rotate_soa<double>({1, 0, 0, 0, 1, 0, 0, 0, 1}, {a, b, c}, {std::span<double>(b), std::span<double>(a), c});
  EXPECT_EQ(a[3], 2);
  EXPECT_EQ(b[3], 1);
}

TEST(PointsArguments, PerPointAndFusedRejectBadSpans) {
  const std::size_t n = 8;
  matrix_buffer<float> mats(n);
  std::vector<float> in(3 * n, 1), out(3 * n, 7), a(n), b(n), c(n - 1), shared(3 * n, 7);
  const auto m = std::as_const(mats).planes();
  expect_rejected([&] { rotate_each_packed(m, std::span<const float>(in).first(21), std::span<float>(out).first(21)); },
                  "matrices[0] has 8");
  // The output overlapping a matrix plane, or an angle span.
  expect_rejected([&] { rotate_each_packed(m, std::span<const float>(in), std::span<float>(mats[0].data(), 3 * n)); },
                  "overlaps matrices[0]");
  expect_rejected([&] { rotate_euler<float>(yaw_pitch_roll, a, b, c, in, out); }, "c has 7");
  const std::span<const float> angle_in_out = std::span<const float>(shared).first(n);
  expect_rejected([&] { rotate_euler<float>(yaw_pitch_roll, a, angle_in_out, a, in, shared); }, "overlaps b");
  EXPECT_TRUE(std::all_of(out.begin(), out.end(), [](float f) { return f == 7; }));
  EXPECT_TRUE(std::all_of(shared.begin(), shared.end(), [](float f) { return f == 7; }));
}

}  // namespace
}  // namespace gimbal
