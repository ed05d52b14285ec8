// gimbal::euler_to_quat, quat_to_matrix and matrix_to_quat on every target this CPU runs, in float
// and double, against gimbal::reference: all 24 conventions at sizes around the vector width and
// unaligned, every angle range, 180-degree rotations, inputs that are not rotations, NaN containment,
// thread counts and the argument checks. The bounds are the ones include/gimbal/quaternion.hpp states.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "gimbal/matrix.hpp"
#include "gimbal/points.hpp"
#include "gimbal/quaternion.hpp"
#include "gimbal/reference.hpp"
#include "parallel.hpp"
#include "support.hpp"

namespace gimbal {
namespace {

using test::angle_range;
using test::offset_planes;

// matrix_to_quat's components (include/gimbal/quaternion.hpp).
template <class T>
constexpr double quat_tolerance() noexcept {
  return std::is_same_v<T, float> ? 2e-7 : 1e-15;
}
// euler_to_quat's components: 3 sincos errors and 3 roundings (include/gimbal/quaternion.hpp).
template <class T>
constexpr double euler_quat_tolerance() noexcept {
  return std::is_same_v<T, float> ? 7.5e-7 : 1.4e-15;
}
template <class T>
constexpr double quat_matrix_tolerance() noexcept {
  return std::is_same_v<T, float> ? 1e-6 : 2e-15;
}

template <class T>
constexpr T nan_v = std::numeric_limits<T>::quiet_NaN();

class Quaternion : public testing::TestWithParam<test::target_and_type> {
 protected:
  simd_target target() const { return GetParam().target; }
  exec serial() const { return {.threads = 1, .target = target()}; }
  std::size_t width(bool is_float) const {
    return is_float ? test::width_of<float>(target()) : test::width_of<double>(target());
  }
};

// Sizes that hit the tails: 0, 1, W-1, W, W+1, a few batches and a remainder, larger.
std::vector<std::size_t> tail_sizes(std::size_t w) { return {0, 1, w - 1, w, w + 1, 3 * w + 2, 1001}; }

template <class T>
double quat_error(const reference::quat& want, T x, T y, T z, T w) {
  return std::max({std::abs(x - want[0]), std::abs(y - want[1]), std::abs(z - want[2]), std::abs(w - want[3])});
}

TEST_P(Quaternion, EulerToQuatMatchesReferenceAtEverySizeRangeAndAlignment) {
  test::with_type(GetParam().type, [&]<class T>() {
    for (const convention& conv : convention::all())
      for (std::size_t n : tail_sizes(width(std::is_same_v<T, float>)))
        for (angle_range range : test::all_ranges) {
          const auto t = test::random_triples<T>(conv, range, n, 17 + n);
          offset_planes<T, 3> in(n, {1, 0, 3});
          test::assign(in, 0, t.a), test::assign(in, 1, t.b), test::assign(in, 2, t.c);
          offset_planes<T, 4> out(n, {0, 1, 2, 3}, nan_v<T>);
          euler_to_quat<T>(conv, in[0], in[1], in[2], out.planes(), serial());
          double worst = 0;
          for (std::size_t i = 0; i < n; ++i) {
            const reference::quat want = reference::euler_to_quat(conv, t.a[i], t.b[i], t.c[i]);
            const double error = quat_error(want, out[0][i], out[1][i], out[2][i], out[3][i]);
            worst = std::max(worst, error);
            ASSERT_LE(error, euler_quat_tolerance<T>())
                << conv.name() << " n=" << n << " i=" << i << " " << test::range_name(range) << " angles " << t.a[i]
                << " " << t.b[i] << " " << t.c[i];
            ASSERT_GE(out[3][i], T(0)) << "w must be >= 0";
          }
        }
  });
}

// Fuzz-found (fuzz_rotations, xzx in float on sse2): each of the six half-angle sines and cosines
// is within an ulp, but their errors have the same sign and add up, with the products' roundings
// (no FMA on sse2), to 2.1e-7 in w = 0.988: above the 2e-7 once stated, within the 3 d + 3 u bound.
TEST_P(Quaternion, EulerToQuatErrorsAddUpWithinTheBound) {
  const float a = -0x1.921fb6p+0f, b = -0x1.1f24f8p+73f, c = 0x1.a21fb6p+0f;
  const convention conv = convention::parse("xzx");
  quat_buffer<float> q(1);
  euler_to_quat<float>(conv, std::span(&a, 1), std::span(&b, 1), std::span(&c, 1), q.planes(), serial());
  const reference::quat want = reference::euler_to_quat(conv, a, b, c);
  EXPECT_LE(quat_error(want, q[0][0], q[1][0], q[2][0], q[3][0]), euler_quat_tolerance<float>());
}

TEST_P(Quaternion, EulerToQuatGivesTheMatrixOfEulerToMatrix) {
  test::with_type(GetParam().type, [&]<class T>() {
    const std::size_t n = 257;
    for (const convention& conv : convention::all()) {
      const auto t = test::random_triples<T>(conv, angle_range::ordinary, n, 5);
      quat_buffer<T> q(n);
      matrix_buffer<T> from_q(n), direct(n);
      euler_to_quat<T>(conv, t.a, t.b, t.c, q.planes(), serial());
      quat_to_matrix<T>(const_planes(q.planes()), from_q.planes(), serial());
      euler_to_matrix<T>(conv, t.a, t.b, t.c, direct.planes(), serial());
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t e = 0; e < 9; ++e)
          ASSERT_NEAR(from_q[e][i], direct[e][i], 2 * test::matrix_tolerance<T>()) << conv.name() << " i=" << i;
    }
  });
}

// Unit quaternions, uniformly distributed (Shoemake's subgroup algorithm), some slightly off unit
// within the tolerance, some not canonical.
template <class T>
std::vector<reference::quat> random_quats(std::size_t n, std::uint64_t seed, double norm_spread = 0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<reference::quat> out(n);
  for (auto& q : out) {
    const double u1 = unit(rng), u2 = 2 * std::numbers::pi * unit(rng), u3 = 2 * std::numbers::pi * unit(rng);
    const double scale = 1 + norm_spread * (2 * unit(rng) - 1);
    q = {std::sqrt(1 - u1) * std::sin(u2), std::sqrt(1 - u1) * std::cos(u2), std::sqrt(u1) * std::sin(u3),
         std::sqrt(u1) * std::cos(u3)};
    for (double& v : q) v = static_cast<double>(static_cast<T>(v * scale));
  }
  return out;
}

template <class T>
offset_planes<T, 4> quat_planes_of(const std::vector<reference::quat>& qs, std::size_t offset = 0) {
  offset_planes<T, 4> p(qs.size(), offset);
  for (std::size_t i = 0; i < qs.size(); ++i)
    for (std::size_t k = 0; k < 4; ++k) p[k][i] = static_cast<T>(qs[i][k]);
  return p;
}

TEST_P(Quaternion, QuatToMatrixMatchesReferenceAtEverySize) {
  test::with_type(GetParam().type, [&]<class T>() {
    for (std::size_t n : tail_sizes(width(std::is_same_v<T, float>))) {
      const auto qs = random_quats<T>(n, 3 + n, 5e-5);  // within rotation_tolerance = 1e-4
      auto in = quat_planes_of<T>(qs, 1);
      offset_planes<T, 9> out(n, 3, nan_v<T>);
      quat_to_matrix<T>(const_planes(in.planes()), out.planes(), serial());
      for (std::size_t i = 0; i < n; ++i) {
        const reference::matrix3 want = reference::quat_to_matrix(qs[i]);
        for (std::size_t e = 0; e < 9; ++e)
          ASSERT_NEAR(out[e][i], want[e], quat_matrix_tolerance<T>()) << "n=" << n << " i=" << i << " e=" << e;
      }
    }
  });
}

TEST_P(Quaternion, MatrixToQuatMatchesReferenceAtEverySizeAndRange) {
  test::with_type(GetParam().type, [&]<class T>() {
    for (std::size_t n : tail_sizes(width(std::is_same_v<T, float>)))
      for (angle_range range : test::all_ranges) {
        const convention& conv = convention::all()[n % 24];
        const auto t = test::random_triples<double>(conv, range, n, 11 + n);
        offset_planes<T, 9> in(n, 2);
        std::vector<reference::matrix3> given(n);
        for (std::size_t i = 0; i < n; ++i) {
          const reference::matrix3 m = reference::euler_to_matrix(conv, t.a[i], t.b[i], t.c[i]);
          for (std::size_t e = 0; e < 9; ++e) in[e][i] = static_cast<T>(m[e]), given[i][e] = in[e][i];
        }
        offset_planes<T, 4> out(n, 1, nan_v<T>);
        matrix_to_quat<T>(const_planes(in.planes()), out.planes(), serial());
        for (std::size_t i = 0; i < n; ++i) {
          const reference::quat want = reference::matrix_to_quat(given[i]);
          ASSERT_LE(quat_error(want, out[0][i], out[1][i], out[2][i], out[3][i]), quat_tolerance<T>())
              << "n=" << n << " i=" << i << " " << test::range_name(range);
        }
      }
  });
}

// 180-degree rotations about many axes: w comes from the antisymmetric part, exactly 0, and the
// axis to the stated accuracy; the quaternion round-trips to the matrix.
TEST_P(Quaternion, HalfTurnsAreExact) {
  test::with_type(GetParam().type, [&]<class T>() {
    std::vector<std::array<double, 3>> axes = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {1, -1, 0},
                                               {0, 1, 1}, {1, 0, -1}, {1, 1, 1}, {-1, 2, 3}, {3, -2, 0.5}};
    const std::size_t n = axes.size();
    matrix_buffer<T> m(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto& u = axes[i];
      const double len = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
      const double v[3] = {u[0] / len, u[1] / len, u[2] / len};
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m[3 * r + c][i] = static_cast<T>(2 * v[r] * v[c] - (r == c ? 1 : 0));
    }
    quat_buffer<T> q(n);
    matrix_to_quat<T>(const_planes(m.planes()), q.planes(), serial());
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_EQ(q[3][i], T(0)) << "w of half turn " << i;
      EXPECT_FALSE(std::signbit(q[3][i]));
      reference::matrix3 given;
      for (int e = 0; e < 9; ++e) given[e] = m[e][i];
      const reference::quat want = reference::matrix_to_quat(given);
      EXPECT_LE(quat_error(want, q[0][i], q[1][i], q[2][i], q[3][i]), quat_tolerance<T>()) << i;
      // First non-zero of x, y, z positive.
      const T first = q[0][i] != 0 ? q[0][i] : (q[1][i] != 0 ? q[1][i] : q[2][i]);
      EXPECT_GT(first, T(0)) << i;
    }
  });
}

// Matrices that are not rotations, and quaternions that are not unit, give NaN in their element
// only; values just inside the tolerance are accepted.
TEST_P(Quaternion, InputsThatAreNotRotationsGiveNaNInTheirElementOnly) {
  test::with_type(GetParam().type, [&]<class T>() {
    const T inf = std::numeric_limits<T>::infinity();
    const reference::matrix3 r = reference::euler_to_matrix(yaw_pitch_roll, 0.3, -0.4, 1.1);
    std::vector<reference::matrix3> ms;
    std::vector<bool> valid;
    auto add = [&](reference::matrix3 m, bool ok) { ms.push_back(m), valid.push_back(ok); };
    add(r, true);
    auto scaled = r;
    for (double& e : scaled) e *= 1.01;
    add(scaled, false);
    auto reflected = r;
    for (int c = 0; c < 3; ++c) reflected[c] = -reflected[c];  // det -1
    add(reflected, false);
    auto sheared = r;
    sheared[1] += 1e-3;
    add(sheared, false);
    auto nearly = r;
    nearly[1] += 2e-5;  // residual 2e-5 < 1e-4: accepted
    add(nearly, true);
    auto nan_entry = r;
    nan_entry[4] = std::numeric_limits<double>::quiet_NaN();
    add(nan_entry, false);
    auto inf_entry = r;
    inf_entry[8] = -std::numeric_limits<double>::infinity();
    add(inf_entry, false);
    auto huge = r;
    huge[0] = 1e30;
    add(huge, false);
    add(reference::matrix3{}, false);  // zero matrix
    for (int k = 0; k < 3; ++k) add(r, true);
    const std::size_t n = ms.size();
    matrix_buffer<T> m(n);
    for (std::size_t i = 0; i < n; ++i)
      for (int e = 0; e < 9; ++e) m[e][i] = static_cast<T>(ms[i][e]);
    quat_buffer<T> q(n);
    matrix_to_quat<T>(const_planes(m.planes()), q.planes(), serial());
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < 4; ++k) EXPECT_EQ(std::isnan(q[k][i]), !valid[i]) << "matrix " << i << " component " << k;

    // Quaternions: unit, off by 2e-4 (rejected), by 5e-5 (accepted), zero, NaN, Inf, huge.
    const std::vector<std::array<T, 4>> qs = {{0.5, 0.5, 0.5, 0.5},       {0.5002, 0.5002, 0.5002, 0.5002},
                                              {0.50005, 0.5, 0.5, 0.5},   {0, 0, 0, 0},
                                              {nan_v<T>, 0, 0, 1},        {0, inf, 0, 0},
                                              {T(1e30), 0, 0, 0},         {0, 0, 0, -1}};
    const std::vector<bool> q_valid = {true, false, true, false, false, false, false, true};
    quat_buffer<T> qin(qs.size());
    for (std::size_t i = 0; i < qs.size(); ++i)
      for (int k = 0; k < 4; ++k) qin[k][i] = qs[i][k];
    matrix_buffer<T> out(qs.size());
    quat_to_matrix<T>(const_planes(qin.planes()), out.planes(), serial());
    for (std::size_t i = 0; i < qs.size(); ++i)
      for (int e = 0; e < 9; ++e) EXPECT_EQ(std::isnan(out[e][i]), !q_valid[i]) << "quaternion " << i << " entry " << e;
  });
}

TEST_P(Quaternion, NonFiniteAngleMakesOnlyItsQuaternionNaN) {
  test::with_type(GetParam().type, [&]<class T>() {
    const std::size_t n = 3 * width(std::is_same_v<T, float>) + 1;
    for (T bad : {nan_v<T>, std::numeric_limits<T>::infinity(), -std::numeric_limits<T>::infinity()})
      for (std::size_t at = 0; at < n; at += 3)
        for (int which = 0; which < 3; ++which) {
          auto t = test::random_triples<T>(yaw_pitch_roll, angle_range::ordinary, n, 2);
          (which == 0 ? t.a : which == 1 ? t.b : t.c)[at] = bad;
          quat_buffer<T> q(n);
          euler_to_quat<T>(yaw_pitch_roll, t.a, t.b, t.c, q.planes(), serial());
          for (std::size_t i = 0; i < n; ++i)
            for (int k = 0; k < 4; ++k) ASSERT_EQ(std::isnan(q[k][i]), i == at) << "i=" << i << " k=" << k;
          // On the SIMD targets the bad lane is the default quiet NaN in all four components, its
          // bits the same wherever the lane sits in its batch (the sign of a propagated NaN would
          // depend on which inlined copy of the kernel computed it).
          if (target() != simd_target::scalar) {
            for (int k = 0; k < 4; ++k)
              ASSERT_EQ(test::bits(q[k][at]), test::bits(std::numeric_limits<T>::quiet_NaN())) << "at=" << at << " k=" << k;
          }
        }
  });
}

// Bit-identical results for 1, 2 and all threads, on sizes that straddle the chunk grid.
TEST_P(Quaternion, ThreadCountsGiveIdenticalBits) {
  test::with_type(GetParam().type, [&]<class T>() {
    const std::size_t n = 3 * detail::chunk_elements + 7;
    const auto t = test::random_triples<T>(convention::parse("xzx"), angle_range::hundred, n, 9);
    std::vector<std::vector<test::bits_of>> runs;
    for (std::size_t threads : {1, 2, 0}) {
      const exec options{.threads = threads, .target = target()};
      quat_buffer<T> q(n);
      matrix_buffer<T> m(n);
      quat_buffer<T> back(n);
      euler_to_quat<T>(convention::parse("xzx"), t.a, t.b, t.c, q.planes(), options);
      quat_to_matrix<T>(const_planes(q.planes()), m.planes(), options);
      matrix_to_quat<T>(const_planes(m.planes()), back.planes(), options);
      std::vector<test::bits_of> all;
      for (int k = 0; k < 4; ++k)
        for (std::size_t i = 0; i < n; ++i) all.push_back(test::bits(q[k][i])), all.push_back(test::bits(back[k][i]));
      for (int e = 0; e < 9; ++e)
        for (std::size_t i = 0; i < n; ++i) all.push_back(test::bits(m[e][i]));
      runs.push_back(std::move(all));
    }
    EXPECT_EQ(runs[0], runs[1]);
    EXPECT_EQ(runs[0], runs[2]);
  });
}

// Non-temporal stores (an explicit exec::streaming_min_bytes; the default never streams) give the
// same bits as normal ones: with the planes in the same alignment phase (streamed, with a padded
// head) and not (normal stores), at sizes around the width and across the AVX-512 unchecked blocks
// (32 batches), with huge and non-finite angles in some blocks (their re-check) and not in others.
TEST_P(Quaternion, EulerToQuatStreamingGivesTheSameBits) {
  test::with_type(GetParam().type, [&]<class T>() {
    const std::size_t w = width(std::is_same_v<T, float>);
    std::vector<std::size_t> sizes = tail_sizes(w);
    sizes.push_back(64 * w + 3);
    sizes.push_back(200 * w + w / 2 + 1);
    const std::array<std::size_t, 4> phases[] = {{1, 1, 1, 1}, {0, 1, 2, 3}};
    for (const char* name : {"zyx", "xzx", "YXZ"})
      for (std::size_t n : sizes)
        for (const auto& offsets : phases) {
          const convention conv = convention::parse(name);
          auto t = test::random_triples<T>(conv, angle_range::ordinary, n, 5 + n);
          for (std::size_t i = 40 * w; i < n && i < 41 * w; ++i) t.b[i] = static_cast<T>(i % 3 == 0 ? 1e30 : -1e25);
          if (n > 70 * w) t.a[70 * w] = std::numeric_limits<T>::infinity(), t.c[70 * w + 1] = nan_v<T>;
          std::vector<std::vector<test::bits_of>> runs;
          for (std::size_t streaming : {std::size_t{0}, std::numeric_limits<std::size_t>::max(), exec::use_default_streaming}) {
            offset_planes<T, 4> out(n, offsets, nan_v<T>);
            euler_to_quat<T>(conv, t.a, t.b, t.c, out.planes(),
                             {.threads = 0, .target = target(), .streaming_min_bytes = streaming});
            std::vector<test::bits_of> all;
            for (int k = 0; k < 4; ++k)
              for (std::size_t i = 0; i < n; ++i) all.push_back(test::bits(out[k][i]));
            runs.push_back(std::move(all));
          }
          EXPECT_EQ(runs[0], runs[1]) << name << " n=" << n << " offset " << offsets[1];
          EXPECT_EQ(runs[0], runs[2]) << name << " n=" << n << " offset " << offsets[1];
        }
  });
}

TEST_P(Quaternion, RejectsBadSpansBeforeWriting) {
  test::with_type(GetParam().type, [&]<class T>() {
    const std::size_t n = 10;
    std::vector<T> a(n, T(0.1)), b(n, T(0.2)), c(n, T(0.3)), short_c(n - 1, T(0.3));
    quat_buffer<T> q(n);
    for (int k = 0; k < 4; ++k) std::fill(q[k].begin(), q[k].end(), T(7));
    auto untouched = [&] {
      for (int k = 0; k < 4; ++k)
        for (T v : q[k]) ASSERT_EQ(v, T(7));
    };
    EXPECT_THROW(euler_to_quat<T>(yaw_pitch_roll, a, b, short_c, q.planes(), serial()), std::invalid_argument);
    untouched();
    auto overlapping = q.planes();
    overlapping[2] = q[1];  // z written over y
    EXPECT_THROW(euler_to_quat<T>(yaw_pitch_roll, a, b, c, overlapping, serial()), std::invalid_argument);
    untouched();
    EXPECT_THROW(euler_to_quat<T>(yaw_pitch_roll, std::span<const T>(q[0]), b, c, q.planes(), serial()),
                 std::invalid_argument);  // input a is output x
    untouched();
    auto null_plane = q.planes();
    null_plane[3] = std::span<T>(static_cast<T*>(nullptr), n);
    EXPECT_THROW(euler_to_quat<T>(yaw_pitch_roll, a, b, c, null_plane, serial()), std::invalid_argument);
    untouched();
    matrix_buffer<T> m(n);
    auto mq = const_planes(m.planes());
    mq[5] = mq[5].first(n - 1);
    EXPECT_THROW(matrix_to_quat<T>(mq, q.planes(), serial()), std::invalid_argument);
    untouched();
    try {
      quat_to_matrix<T>(const_planes(q.planes()), matrix_planes<T>{q[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8]},
                        serial());
      FAIL() << "output overlapping an input must throw";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("quat_to_matrix"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("out[0]"), std::string::npos) << e.what();
    }
    untouched();
  });
}

INSTANTIATE_TEST_SUITE_P(Targets, Quaternion, testing::ValuesIn(test::supported_targets_and_types()),
                         test::target_and_type_name);

}  // namespace
}  // namespace gimbal
