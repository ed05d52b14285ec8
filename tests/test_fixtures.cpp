// The scipy reference vectors (tests/data, copied from ../shared/fixtures; format in
// tests/data/README.md): every euler_SEQ.txt line's 9 matrix entries against gimbal::reference and
// against gimbal::euler_to_matrix on every target, in double (1e-14) and float (1e-6).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "gimbal/matrix.hpp"
#include "gimbal/reference.hpp"
#include "support.hpp"

namespace gimbal {
namespace {

struct euler_line {
  std::array<double, 3> angles;
  std::array<double, 9> matrix;
  std::array<double, 4> quaternion;  // x y z w
};

// All numbers of every non-empty line; fails the test when a line has not `count` numbers.
std::vector<std::vector<double>> read_numbers(const std::string& path, std::size_t count) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot open " << path;
  std::vector<std::vector<double>> lines;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    std::istringstream fields(line);
    std::vector<double> values;
    for (double v; fields >> v;) values.push_back(v);
    EXPECT_TRUE(fields.eof()) << path << ":" << number << ": not a number";
    EXPECT_EQ(values.size(), count) << path << ":" << number;
    if (values.size() == count) lines.push_back(std::move(values));
  }
  return lines;
}

std::string data_path(const std::string& kind, const convention& conv) {
  return std::string(GIMBAL_TEST_DATA_DIR) + "/" + kind + "_" + conv.name() + ".txt";
}

std::vector<euler_line> read_euler(const convention& conv) {
  std::vector<euler_line> out;
  for (const auto& v : read_numbers(data_path("euler", conv), 16)) {
    euler_line l;
    std::copy(v.begin(), v.begin() + 3, l.angles.begin());
    std::copy(v.begin() + 3, v.begin() + 12, l.matrix.begin());
    std::copy(v.begin() + 12, v.end(), l.quaternion.begin());
    out.push_back(l);
  }
  return out;
}

TEST(Fixtures, EveryConventionHasBothFilesOf200Lines) {
  for (const convention& conv : convention::all()) {
    EXPECT_EQ(read_numbers(data_path("euler", conv), 16).size(), 200u) << conv.name();
    EXPECT_EQ(read_numbers(data_path("decompose", conv), 12).size(), 200u) << conv.name();
  }
}

// The fixture's quaternion and matrix describe the same rotation (guards the parsing of columns).
TEST(Fixtures, QuaternionAndMatrixAgree) {
  for (const convention& conv : convention::all())
    for (const euler_line& l : read_euler(conv)) {
      const auto [x, y, z, w] = l.quaternion;
      const std::array<double, 9> q{1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
                                     2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                                     2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
      for (std::size_t e = 0; e < 9; ++e) ASSERT_NEAR(q[e], l.matrix[e], 1e-14) << conv.name();
    }
}

TEST(Fixtures, ReferenceMatchesScipy) {
  for (const convention& conv : convention::all()) {
    std::size_t line = 0;
    for (const euler_line& l : read_euler(conv)) {
      ++line;
      const reference::matrix3 m = reference::euler_to_matrix(conv, l.angles[0], l.angles[1], l.angles[2]);
      for (std::size_t e = 0; e < 9; ++e)
        EXPECT_NEAR(m[e], l.matrix[e], 1e-14) << data_path("euler", conv) << ":" << line << " entry " << e;
    }
  }
}

// Rebuilding the matrix from scipy's decomposed angles gives it back: a check of the decompose
// files a later issue relies on. Away from gimbal lock (lines 26..200) to 1e-14; in gimbal lock
// (lines 1..25, where scipy sets the third angle to zero) scipy's angles themselves are only good
// to about sqrt(machine epsilon) (1.5e-8), so the rebuilt matrix is held to 1e-7 there.
TEST(Fixtures, DecomposedAnglesRebuildTheirMatrix) {
  double worst_lock = 0, worst_free = 0;
  for (const convention& conv : convention::all()) {
    std::size_t line = 0;
    for (const auto& v : read_numbers(data_path("decompose", conv), 12)) {
      const bool lock = ++line <= 25;
      const reference::matrix3 m = reference::euler_to_matrix(conv, v[9], v[10], v[11]);
      for (std::size_t e = 0; e < 9; ++e) {
        double& worst = lock ? worst_lock : worst_free;
        worst = std::max(worst, std::abs(m[e] - v[e]));
        EXPECT_NEAR(m[e], v[e], lock ? 1e-7 : 1e-14) << data_path("decompose", conv) << ":" << line << " entry " << e;
      }
    }
  }
  std::printf("[ measured ] decompose fixtures rebuilt by the reference: max error %.3g in gimbal lock, %.3g elsewhere\n",
              worst_lock, worst_free);
}

class FixturesOnTarget : public testing::TestWithParam<simd_target> {};

// Double: within 1e-14 of scipy. Float: the angles are rounded to float first, so the kernel is
// held to its 1e-6 against the reference at the rounded angles, and against scipy to 1e-6 plus what
// the rounding of the angles alone can move an entry (each elementary rotation is 1-Lipschitz in
// its angle: |dR_ij| <= |da| + |db| + |dc|).
TEST_P(FixturesOnTarget, KernelMatchesScipyInFloatAndDouble) {
  exec options;
  options.target = GetParam();
  for (const convention& conv : convention::all()) {
    const std::vector<euler_line> lines = read_euler(conv);
    const std::size_t n = lines.size();
    std::vector<double> ad(n), bd(n), cd(n);
    std::vector<float> af(n), bf(n), cf(n);
    for (std::size_t i = 0; i < n; ++i) {
      ad[i] = lines[i].angles[0], bd[i] = lines[i].angles[1], cd[i] = lines[i].angles[2];
      af[i] = static_cast<float>(ad[i]), bf[i] = static_cast<float>(bd[i]), cf[i] = static_cast<float>(cd[i]);
    }
    matrix_buffer<double> md(n);
    matrix_buffer<float> mf(n);
    euler_to_matrix<double>(conv, ad, bd, cd, md.planes(), options);
    euler_to_matrix<float>(conv, af, bf, cf, mf.planes(), options);
    for (std::size_t i = 0; i < n; ++i) {
      const reference::matrix3 at_float = reference::euler_to_matrix(conv, af[i], bf[i], cf[i]);
      const double rounding = std::abs(af[i] - ad[i]) + std::abs(bf[i] - bd[i]) + std::abs(cf[i] - cd[i]);
      for (std::size_t e = 0; e < 9; ++e) {
        const std::string where = data_path("euler", conv) + ":" + std::to_string(i + 1) + " entry " +
                                  std::to_string(e) + " on " + std::string(target_name(GetParam()));
        EXPECT_NEAR(md[e][i], lines[i].matrix[e], 1e-14) << where << " (double)";
        EXPECT_NEAR(mf[e][i], at_float[e], 1e-6) << where << " (float, against the reference)";
        EXPECT_NEAR(mf[e][i], lines[i].matrix[e], 1e-6 + rounding + 1e-14) << where << " (float, against scipy)";
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Targets, FixturesOnTarget, testing::ValuesIn(test::supported_targets()),
                         test::target_param_name);

}  // namespace
}  // namespace gimbal
