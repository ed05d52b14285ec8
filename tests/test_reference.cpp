// gimbal::reference, the oracle of every other test, against matrices derived by hand: the
// elementary rotations, the yaw-pitch-roll formula, one proper Euler formula, the extrinsic
// relation, orthonormality and non-finite input.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "gimbal/reference.hpp"
#include "support.hpp"

namespace gimbal {
namespace {

using reference::matrix3;
constexpr double pi = std::numbers::pi;

// Matrices computed from sines and cosines in a different order than the reference's products
// agree to a few ulp of 1.
constexpr double close = 4e-16;

void expect_near(const matrix3& got, const matrix3& want, double tolerance, const std::string& where) {
  for (std::size_t e = 0; e < 9; ++e)
    EXPECT_NEAR(got[e], want[e], tolerance) << where << ", entry (" << e / 3 << ", " << e % 3 << ")";
}

std::array<double, 3> rotate(const matrix3& m, const std::array<double, 3>& v) {
  return {m[0] * v[0] + m[1] * v[1] + m[2] * v[2], m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
          m[6] * v[0] + m[7] * v[1] + m[8] * v[2]};
}

TEST(Reference, ElementaryRotationsAreActiveAndRightHanded) {
  // A quarter turn about each axis takes the next axis to the one after it: x -> y about z,
  // y -> z about x, z -> x about y (right-handed, acting on column vectors).
  const std::array<double, 3> ex{1, 0, 0}, ey{0, 1, 0}, ez{0, 0, 1};
  auto expect_vec = [](const std::array<double, 3>& got, const std::array<double, 3>& want, const char* what) {
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], want[k], 1e-16) << what << " component " << k;
  };
  expect_vec(rotate(reference::axis_rotation(axis::z, pi / 2), ex), ey, "Rz(pi/2) x");
  expect_vec(rotate(reference::axis_rotation(axis::x, pi / 2), ey), ez, "Rx(pi/2) y");
  expect_vec(rotate(reference::axis_rotation(axis::y, pi / 2), ez), ex, "Ry(pi/2) z");
  expect_vec(rotate(reference::axis_rotation(axis::y, pi / 2), ex), {0, 0, -1}, "Ry(pi/2) x");
  // The axis itself is fixed.
  expect_vec(rotate(reference::axis_rotation(axis::x, 0.7), ex), ex, "Rx x");
  expect_vec(rotate(reference::axis_rotation(axis::y, 0.7), ey), ey, "Ry y");
  expect_vec(rotate(reference::axis_rotation(axis::z, 0.7), ez), ez, "Rz z");
}

TEST(Reference, ElementaryRotationsMatchTheirFormulas) {
  for (double t : {0.0, 0.3, -1.2, 2.5, pi, -pi / 3}) {
    const double c = std::cos(t), s = std::sin(t);
    EXPECT_EQ(reference::axis_rotation(axis::x, t), (matrix3{1, 0, 0, 0, c, -s, 0, s, c})) << t;
    EXPECT_EQ(reference::axis_rotation(axis::y, t), (matrix3{c, 0, s, 0, 1, 0, -s, 0, c})) << t;
    EXPECT_EQ(reference::axis_rotation(axis::z, t), (matrix3{c, -s, 0, s, c, 0, 0, 0, 1})) << t;
  }
}

TEST(Reference, MultiplyIsTheMatrixProduct) {
  const matrix3 m{1, 2, 3, 4, 5, 6, 7, 8, 10}, n{-1, 0, 2, 3, 1, -2, 0.5, 4, 1};
  EXPECT_EQ(reference::multiply(m, n), (matrix3{6.5, 14, 1, 14, 29, 4, 22, 48, 8}));
}

// Yaw-pitch-roll (intrinsic ZYX), R = Rz(y) Ry(p) Rx(r) written out by hand.
TEST(Reference, YawPitchRollMatchesTheHandDerivedMatrix) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> angle(-pi, pi);
  for (int trial = 0; trial < 200; ++trial) {
    const double yaw = angle(rng), pitch = angle(rng) / 2, roll = angle(rng);
    const double cy = std::cos(yaw), sy = std::sin(yaw), cp = std::cos(pitch), sp = std::sin(pitch),
                 cr = std::cos(roll), sr = std::sin(roll);
    const matrix3 want{cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
                       sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,  //
                       -sp,     cp * sr,                cp * cr};
    expect_near(reference::euler_to_matrix(yaw_pitch_roll, yaw, pitch, roll), want, close, "ZYX");
    // Extrinsic xyz with (roll, pitch, yaw) is the same rotation.
    expect_near(reference::euler_to_matrix(convention::parse("xyz"), roll, pitch, yaw), want, close, "xyz");
  }
}

// Intrinsic XYZ, R = Rx(a) Ry(b) Rz(c), and proper Euler ZXZ, R = Rz(a) Rx(b) Rz(c), by hand.
TEST(Reference, XyzAndZxzMatchTheHandDerivedMatrices) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> angle(-pi, pi);
  for (int trial = 0; trial < 200; ++trial) {
    const double a = angle(rng), b = angle(rng), c = angle(rng);
    const double c1 = std::cos(a), s1 = std::sin(a), c2 = std::cos(b), s2 = std::sin(b), c3 = std::cos(c),
                 s3 = std::sin(c);
    const matrix3 xyz{c2 * c3,                -c2 * s3,                s2,        //
                      c1 * s3 + c3 * s1 * s2, c1 * c3 - s1 * s2 * s3,  -c2 * s1,  //
                      s1 * s3 - c1 * c3 * s2, c3 * s1 + c1 * s2 * s3,  c1 * c2};
    expect_near(reference::euler_to_matrix(convention::parse("XYZ"), a, b, c), xyz, close, "XYZ");
    const matrix3 zxz{c1 * c3 - c2 * s1 * s3, -c1 * s3 - c2 * c3 * s1, s1 * s2,  //
                      c3 * s1 + c1 * c2 * s3, c1 * c2 * c3 - s1 * s3,  -c1 * s2,  //
                      s2 * s3,                c3 * s2,                 c2};
    expect_near(reference::euler_to_matrix(convention::parse("ZXZ"), a, b, c), zxz, close, "ZXZ");
  }
}

// Every convention is its literal product: intrinsic "PQR" is R_P(a) R_Q(b) R_R(c), extrinsic
// "pqr" is R_r(c) R_q(b) R_p(a), i.e. intrinsic "RQP" with (c, b, a), to the bit.
TEST(Reference, EveryConventionIsItsLiteralProduct) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> angle(-4, 4);
  for (const convention& conv : convention::all())
    for (int trial = 0; trial < 20; ++trial) {
      const double a = angle(rng), b = angle(rng), c = angle(rng);
      const auto ax = conv.axes();
      const matrix3 p = reference::axis_rotation(ax[0], a), q = reference::axis_rotation(ax[1], b),
                    r = reference::axis_rotation(ax[2], c);
      const matrix3 want = conv.intrinsic() ? reference::multiply(reference::multiply(p, q), r)
                                            : reference::multiply(reference::multiply(r, q), p);
      EXPECT_EQ(reference::euler_to_matrix(conv, a, b, c), want) << conv.name();
      if (conv.extrinsic()) {
        EXPECT_EQ(reference::euler_to_matrix(conv, a, b, c), reference::euler_to_matrix(conv.as_intrinsic(), c, b, a))
            << conv.name();
      }
      // Intrinsic rotations compose right to left on a vector: the last angle acts first.
      const std::array<double, 3> v{0.3, -0.5, 0.8};
      const std::array<double, 3> stepwise = conv.intrinsic() ? rotate(p, rotate(q, rotate(r, v)))
                                                              : rotate(r, rotate(q, rotate(p, v)));
      const std::array<double, 3> direct = rotate(reference::euler_to_matrix(conv, a, b, c), v);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(direct[k], stepwise[k], 1e-15) << conv.name();
    }
}

TEST(Reference, SingleNonZeroAngleIsTheElementaryRotation) {
  for (const convention& conv : convention::all()) {
    const auto ax = conv.axes();
    EXPECT_EQ(reference::euler_to_matrix(conv, 0.9, 0, 0), reference::axis_rotation(ax[0], 0.9)) << conv.name();
    EXPECT_EQ(reference::euler_to_matrix(conv, 0, 0.9, 0), reference::axis_rotation(ax[1], 0.9)) << conv.name();
    EXPECT_EQ(reference::euler_to_matrix(conv, 0, 0, 0.9), reference::axis_rotation(ax[2], 0.9)) << conv.name();
    EXPECT_EQ(reference::euler_to_matrix(conv, 0, 0, 0), (matrix3{1, 0, 0, 0, 1, 0, 0, 0, 1})) << conv.name();
  }
}

TEST(Reference, IsOrthonormalWithUnitDeterminant) {
  std::mt19937_64 rng(14);
  for (const convention& conv : convention::all())
    for (test::angle_range range : test::all_ranges) {
      const test::triples<double> t = test::random_triples<double>(conv, range, 200, rng());
      for (std::size_t i = 0; i < t.size(); ++i) {
        const matrix3 m = reference::euler_to_matrix(conv, t.a[i], t.b[i], t.c[i]);
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) {
            double dot = 0;
            for (int k = 0; k < 3; ++k) dot += m[3 * k + r] * m[3 * k + c];
            EXPECT_NEAR(dot, r == c ? 1.0 : 0.0, 1e-15) << conv.name() << " " << test::range_name(range);
          }
        const double det = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
                           m[2] * (m[3] * m[7] - m[4] * m[6]);
        EXPECT_NEAR(det, 1.0, 1e-15) << conv.name() << " " << test::range_name(range);
      }
    }
}

TEST(Reference, NonFiniteAngleGivesAllNaN) {
  const double bad_values[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                               -std::numeric_limits<double>::infinity()};
  for (const convention& conv : convention::all())
    for (double bad : bad_values)
      for (int which = 0; which < 3; ++which) {
        double angles[3] = {0.1, 0.2, 0.3};
        angles[which] = bad;
        const matrix3 m = reference::euler_to_matrix(conv, angles[0], angles[1], angles[2]);
        for (double x : m) EXPECT_TRUE(std::isnan(x)) << conv.name() << " " << bad << " in angle " << which;
      }
  // Huge but finite is not bad.
  for (double x : reference::euler_to_matrix(yaw_pitch_roll, 1e300, -1e300, 1.7e308)) EXPECT_TRUE(std::isfinite(x));
}

}  // namespace
}  // namespace gimbal
