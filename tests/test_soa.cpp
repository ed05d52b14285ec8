// gimbal::soa_buffer: every plane 64-byte aligned and disjoint, sizes, moves, views.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <new>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "gimbal/matrix.hpp"
#include "gimbal/reference.hpp"
#include "gimbal/soa.hpp"
#include "support.hpp"

namespace gimbal {
namespace {

template <class T>
std::uintptr_t address(const T* p) {
  return reinterpret_cast<std::uintptr_t>(p);
}

static_assert(!std::is_copy_constructible_v<matrix_buffer<float>>);
static_assert(!std::is_copy_assignable_v<matrix_buffer<float>>);
static_assert(std::is_nothrow_move_constructible_v<matrix_buffer<double>>);
static_assert(std::is_nothrow_move_assignable_v<matrix_buffer<double>>);
static_assert(matrix_buffer<float>::plane_count() == 9 && vec3_buffer<double>::plane_count() == 3);
static_assert(entry(0, 0) == 0 && entry(1, 2) == 5 && entry(2, 2) == 8);

template <class T, std::size_t Planes>
void check_layout(std::size_t n) {
  soa_buffer<T, Planes> buffer(n);
  SCOPED_TRACE(testing::Message() << Planes << " planes of " << n << " " << test::type_name<T>());
  ASSERT_EQ(buffer.size(), n);
  const auto views = buffer.planes();
  for (std::size_t p = 0; p < Planes; ++p) {
    ASSERT_EQ(buffer[p].size(), n);
    EXPECT_EQ(views[p].data(), buffer[p].data());
    EXPECT_EQ(views[p].size(), n);
    EXPECT_EQ(std::as_const(buffer).planes()[p].data(), buffer[p].data());
    if (n == 0) continue;
    EXPECT_EQ(address(buffer[p].data()) % 64, 0u) << "plane " << p;
    if (p > 0) {
      const std::uintptr_t gap = address(buffer[p].data()) - address(buffer[p - 1].data());
      EXPECT_GE(gap, n * sizeof(T)) << "plane " << p << " overlaps the one before";
    }
  }
  if (n == 0) return;
  // Every element of every plane is writable and keeps its own value.
  for (std::size_t p = 0; p < Planes; ++p)
    for (std::size_t i = 0; i < n; ++i) buffer[p][i] = static_cast<T>(p * 100000 + i);
  for (std::size_t p = 0; p < Planes; ++p)
    for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(buffer[p][i], static_cast<T>(p * 100000 + i)) << p << " " << i;
}

TEST(SoaBuffer, EveryPlaneIsAlignedAndDisjoint) {
  for (std::size_t n : {0, 1, 2, 7, 15, 16, 17, 63, 64, 65, 511, 512, 513, 1000, 4096, 100003}) {
    check_layout<float, 9>(n);
    check_layout<double, 9>(n);
    check_layout<float, 3>(n);
    check_layout<double, 3>(n);
    check_layout<float, 1>(n);
  }
}

// soa.hpp pads each plane by one extra cache line so that planes are never a multiple of 4 KiB
// apart (which would make the 9 output streams alias in L1 and in the store buffer's 4K check).
// LIBRARY BUG (performance; reported to the lead; keep this test): the extra line is added after
// rounding n up, so whenever the rounded size is 4 KiB - 64 B (mod 4 KiB) the stride is an exact
// multiple of 4 KiB: matrix_buffer<float>(1000) (1008 + 16 floats = 4096 B) and
// matrix_buffer<double>(500) (504 + 8 doubles = 4096 B) both have planes exactly 4096 B apart.
TEST(SoaBuffer, PlanesAreNeverAMultipleOf4KiBApart) {
  auto stride = [](const auto& buffer) { return address(buffer[1].data()) - address(buffer[0].data()); };
  std::vector<std::string> aliased;
  for (std::size_t n = 1; n <= 5000; ++n) {
    if (stride(matrix_buffer<float>(n)) % 4096 == 0) aliased.push_back("float " + std::to_string(n));
    if (stride(matrix_buffer<double>(n)) % 4096 == 0) aliased.push_back("double " + std::to_string(n));
  }
  std::string first;
  for (std::size_t k = 0; k < aliased.size() && k < 6; ++k) first += " " + aliased[k];
  EXPECT_TRUE(aliased.empty()) << aliased.size() << " sizes in 1..5000 have planes a multiple of 4 KiB apart, e.g."
                               << first;
}

TEST(SoaBuffer, DefaultIsEmpty) {
  matrix_buffer<float> empty;
  EXPECT_EQ(empty.size(), 0u);
  for (const auto& plane : empty.planes()) EXPECT_TRUE(plane.empty());
}

TEST(SoaBuffer, MoveTransfersThePlanesAndEmptiesTheSource) {
  matrix_buffer<double> a(100);
  a[4][7] = 42.0;
  const double* plane4 = a[4].data();
  matrix_buffer<double> b(std::move(a));
  EXPECT_EQ(b.size(), 100u);
  EXPECT_EQ(b[4].data(), plane4);
  EXPECT_EQ(b[4][7], 42.0);
  EXPECT_EQ(a.size(), 0u);  // NOLINT(bugprone-use-after-move): moved-from state is specified
  for (const auto& plane : a.planes()) EXPECT_TRUE(plane.empty());

  matrix_buffer<double> c(5);
  c = std::move(b);
  EXPECT_EQ(c.size(), 100u);
  EXPECT_EQ(c[4].data(), plane4);
  EXPECT_EQ(b.size(), 0u);  // NOLINT(bugprone-use-after-move)

  matrix_buffer<double>& alias = c;
  c = std::move(alias);  // self-move keeps the contents
  EXPECT_EQ(c.size(), 100u);
  EXPECT_EQ(c[4][7], 42.0);
}

// A size whose planes cannot be addressed is a length_error, not a small buffer that claims to
// be huge.
TEST(SoaBuffer, ImpossibleSizesThrowLengthError) {
  constexpr std::size_t max = std::numeric_limits<std::size_t>::max();
  EXPECT_THROW((soa_buffer<float, 3>(max / 4)), std::length_error);
  EXPECT_THROW((soa_buffer<double, 9>(max / 8 / 9 + 1)), std::length_error);
  // LIBRARY BUG (reported to the lead; keep this test): soa_buffer::padded() rounds n up with
  // n + per_line - 1, which wraps around for n within a cache line of SIZE_MAX, so the size check
  // passes and soa_buffer<double, 9>(SIZE_MAX) returns 9 planes of 8 elements of storage that
  // report size() == SIZE_MAX. Expected: std::length_error.
  for (std::size_t n : {max, max - 1, max - 6}) {
    try {
      soa_buffer<double, 9> huge(n);
      ADD_FAILURE() << "soa_buffer<double, 9>(" << n << ") did not throw; size() = " << huge.size();
    } catch (const std::length_error&) {
    } catch (const std::bad_alloc&) {
    }
  }
}

// The buffers are what the batch calls take: planes() is a matrix_planes<T>.
TEST(SoaBuffer, PlanesFeedTheBatchCalls) {
  constexpr std::size_t n = 33;
  vec3_buffer<float> angles(n);
  for (std::size_t i = 0; i < n; ++i) {
    angles[0][i] = 0.1f * static_cast<float>(i);
    angles[1][i] = -0.05f * static_cast<float>(i);
    angles[2][i] = 0.02f * static_cast<float>(i);
  }
  matrix_buffer<float> out(n);
  const vec3_buffer<float>& in = angles;
  euler_to_matrix<float>(yaw_pitch_roll, in[0], in[1], in[2], out.planes());
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t row = 0; row < 3; ++row)
      for (std::size_t col = 0; col < 3; ++col) {
        const double want =
            reference::euler_to_matrix(yaw_pitch_roll, angles[0][i], angles[1][i], angles[2][i])[entry(row, col)];
        EXPECT_NEAR(out[entry(row, col)][i], want, 1e-6);
      }
}

}  // namespace
}  // namespace gimbal
