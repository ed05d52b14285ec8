// gimbal::atan2 on every target, float and double: C99 Annex F special cases bit for bit, the ulp
// bound (tests/ulp.hpp, the one trig.hpp states) on random pairs of every magnitude and where the
// quadrant fix-up is delicate (results near 0, +-pi/2, +-pi, |y| ~ |x|), lane independence, sizes,
// alignment, thread counts, in place, argument checks and floating-point exception flags.
// References: std::atan2 in double for float results, in long double for double results.
#include <gtest/gtest.h>

#include <algorithm>
#include <cfenv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "gimbal/trig.hpp"
#include "support.hpp"
#include "ulp.hpp"

namespace gimbal {
namespace {

template <class T>
struct pairs {
  std::vector<T> y, x;
  void add(T yv, T xv) { y.push_back(yv), x.push_back(xv); }
  std::size_t size() const noexcept { return y.size(); }
};

// Values whose pairs cover every special case of Annex F and the extremes of the finite range.
template <class T>
std::vector<T> special_values() {
  using L = std::numeric_limits<T>;
  std::vector<T> v = {T(0),       L::infinity(),   L::quiet_NaN(), L::signaling_NaN(), T(1),    T(2.5),
                      L::denorm_min(), L::min(),   L::max(),       T(1e-30),           T(1e30), static_cast<T>(std::numbers::pi)};
  const std::size_t n = v.size();
  for (std::size_t i = 0; i < n; ++i) v.push_back(-v[i]);
  return v;
}

// Annex F's value for a pair it specifies (a zero, an infinity or a NaN, and |y| == |x|: not Annex
// F, but exact here); false for the rest.
template <class T>
bool annex_f(T y, T x, T& want) {
  const T pi = static_cast<T>(std::numbers::pi), half = static_cast<T>(std::numbers::pi / 2),
          quarter = static_cast<T>(std::numbers::pi / 4), three_quarters = static_cast<T>(3 * std::numbers::pi / 4);
  const bool x_negative = std::signbit(x);
  if (std::isnan(y) || std::isnan(x)) want = std::numeric_limits<T>::quiet_NaN();
  else if (y == 0) want = std::copysign(x_negative ? pi : T(0), y);
  else if (x == 0) want = std::copysign(half, y);
  else if (std::isinf(y) && std::isinf(x)) want = std::copysign(x_negative ? three_quarters : quarter, y);
  else if (std::isinf(y)) want = std::copysign(half, y);
  else if (std::isinf(x)) want = std::copysign(x_negative ? pi : T(0), y);
  else if (std::fabs(y) == std::fabs(x)) want = std::copysign(x_negative ? three_quarters : quarter, y);
  else return false;
  return true;
}

class Atan2 : public testing::TestWithParam<test::target_and_type> {
 protected:
  exec on_target(std::size_t threads = 1) const {
    exec options;
    options.target = GetParam().target;
    options.threads = threads;
    return options;
  }
  template <class T>
  std::vector<T> run(const pairs<T>& p, std::size_t threads = 1) const {
    std::vector<T> out(p.size(), T(-7));
    atan2<T>(p.y, p.x, out, on_target(threads));
    return out;
  }
  // Every result within the target's bound; prints and returns the largest error, in ulps.
  template <class T>
  double check_ulp(const pairs<T>& p, const char* what) const {
    using W = std::conditional_t<sizeof(T) == 4, double, long double>;
    const double bound = ulp::atan2_bound(GetParam().target);
    const std::vector<T> out = run(p);
    double worst = 0;
    std::size_t failures = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const W want = std::atan2(static_cast<W>(p.y[i]), static_cast<W>(p.x[i]));
      const double err = std::isnan(out[i]) ? INFINITY : ulp::error<T, W>(out[i], want);
      worst = std::max(worst, err);
      if (!(err <= bound) && failures++ < 5)
        ADD_FAILURE() << target_name(GetParam().target) << " " << test::type_name<T>() << ", " << what
                      << ": atan2(" << std::hexfloat << p.y[i] << ", " << p.x[i] << ") = " << out[i] << " vs "
                      << static_cast<double>(want) << std::defaultfloat << " (" << err << " ulp), bound " << bound;
    }
    EXPECT_EQ(failures, 0u) << what;
    std::printf("[ measured ] atan2 %s %s, %s: max %.3f ulp over %zu pairs\n",
                std::string(target_name(GetParam().target)).c_str(), test::type_name<T>(), what, worst, p.size());
    return worst;
  }
};

TEST_P(Atan2, SpecialCasesAreExact) {
  test::with_type(GetParam().type, [&]<class T>() {
    const std::vector<T> v = special_values<T>();
    pairs<T> p;
    for (T y : v)
      for (T x : v) p.add(y, x);
    const std::vector<T> out = run(p);
    std::size_t checked = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      T want;
      if (!annex_f(p.y[i], p.x[i], want)) continue;
      ++checked;
      if (std::isnan(want)) {
        EXPECT_TRUE(std::isnan(out[i])) << "atan2(" << p.y[i] << ", " << p.x[i] << ") = " << out[i];
        continue;
      }
      EXPECT_EQ(test::bits(out[i]), test::bits(want))
          << "atan2(" << std::hexfloat << p.y[i] << ", " << p.x[i] << ") = " << out[i] << ", want " << want;
      // The oracle is Annex F as std::atan2 implements it.
      EXPECT_EQ(test::bits(std::atan2(p.y[i], p.x[i])), test::bits(want)) << "libm disagrees for " << p.y[i] << ", " << p.x[i];
    }
    EXPECT_GT(checked, p.size() / 2);
  });
}

TEST_P(Atan2, WithinDocumentedUlpOnRandomPairs) {
  test::with_type(GetParam().type, [&]<class T>() {
    std::mt19937_64 rng(41);
    std::uniform_real_distribution<double> unit(-1, 1);
    pairs<T> square;
    for (int i = 0; i < 40000; ++i) square.add(static_cast<T>(unit(rng)), static_cast<T>(unit(rng)));
    check_ulp(square, "uniform in [-1,1]^2");

    // Both coordinates log-uniform over every magnitude, denormals included: every ratio, from
    // results that underflow to results at pi/2 - tiny and pi - tiny.
    const double lo = std::log2(static_cast<double>(std::numeric_limits<T>::denorm_min()));
    const double hi = std::log2(static_cast<double>(std::numeric_limits<T>::max()));
    std::uniform_real_distribution<double> exponent(lo, hi);
    pairs<T> wide;
    for (int i = 0; i < 40000; ++i) {
      const T y = static_cast<T>(std::exp2(exponent(rng))), x = static_cast<T>(std::exp2(exponent(rng)));
      wide.add(i & 1 ? y : -y, i & 2 ? x : -x);
    }
    check_ulp(wide, "log-uniform over all magnitudes");
  });
}

// Where the quadrant fix-up meets cancellation or a binade edge: |y| ~ |x| (results near +-pi/4,
// +-3pi/4), x < 0 with tiny y (results near +-pi), tiny x (near +-pi/2), ratios near tan(pi/8).
TEST_P(Atan2, WithinDocumentedUlpNearQuadrantEdges) {
  test::with_type(GetParam().type, [&]<class T>() {
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> unit(-1, 1), scale(-20, 20), small(-60, -1);
    pairs<T> p;
    for (int i = 0; i < 30000; ++i) {
      const double s = std::exp2(scale(rng)), a = unit(rng);
      const double tiny = unit(rng) * std::exp2(small(rng));
      switch (i % 4) {
        case 0: p.add(static_cast<T>(s * a), static_cast<T>(s * a * (1 + tiny))); break;      // |y| ~ |x|
        case 1: p.add(static_cast<T>(s * tiny), static_cast<T>(-s * std::fabs(a))); break;    // near +-pi
        case 2: p.add(static_cast<T>(s * a), static_cast<T>(s * tiny)); break;                // near +-pi/2
        default: p.add(static_cast<T>(s * (std::numbers::sqrt2 - 1) * (1 + tiny)), static_cast<T>(i & 4 ? s : -s));
      }
    }
    check_ulp(p, "near +-pi/4, +-pi, +-pi/2, tan(pi/8)");
  });
}

// A pair's bits do not depend on the batch size, the position, or the neighbours: every size from
// 1 to 3W+2 (whole batches and every tail length), the pair at every position, next to NaN,
// infinite, zero, huge and denormal neighbours.
TEST_P(Atan2, LanesAreIndependentOfPositionSizeAndNeighbours) {
  test::with_type(GetParam().type, [&]<class T>() {
    using L = std::numeric_limits<T>;
    const std::size_t w = test::width_of<T>(GetParam().target);
    const pairs<T> probes{{T(0.7), T(-2.5), T(1e-3), T(1), T(-0.0), L::denorm_min(), T(3e37), T(1)},
                          {T(0.2), T(-1), T(-4), T(1), T(-2), T(1), L::denorm_min(), -L::infinity()}};
    const std::vector<T> neighbours = {L::quiet_NaN(), L::infinity(), T(0), T(-1e30), L::denorm_min(), -L::infinity(),
                                       T(-0.0),        L::max(),      L::signaling_NaN()};
    for (std::size_t k = 0; k < probes.size(); ++k) {
      const T want = run(pairs<T>{{probes.y[k]}, {probes.x[k]}})[0];
      for (std::size_t n = 1; n <= 3 * w + 2; ++n)
        for (std::size_t pos = 0; pos < n; ++pos)
          for (int pattern = 0; pattern < 2; ++pattern) {
            pairs<T> p;
            for (std::size_t i = 0; i < n; ++i) {
              const T a = neighbours[i % neighbours.size()], b = neighbours[(i * 5 + 3) % neighbours.size()];
              pattern == 0 ? p.add(a, b) : p.add(T(0.1) * static_cast<T>(i), a);
            }
            p.y[pos] = probes.y[k], p.x[pos] = probes.x[k];
            ASSERT_EQ(test::bits(run(p)[pos]), test::bits(want))
                << "atan2(" << probes.y[k] << ", " << probes.x[k] << ") at " << pos << " of " << n;
          }
    }
    EXPECT_TRUE(run(pairs<T>{}).empty());  // n = 0 is fine
  });
}

// Sizes around the batch width and a large one, every span at its own misalignment, threads 1, 2,
// 3 and all: the same bits as each pair alone (lanes are independent, so alone is the oracle).
TEST_P(Atan2, SizesAlignmentsAndThreadCountsGiveIdenticalBits) {
  test::with_type(GetParam().type, [&]<class T>() {
    const std::size_t w = test::width_of<T>(GetParam().target);
    std::mt19937_64 rng(43);
    std::uniform_real_distribution<double> unit(-1, 1);
    for (std::size_t n : {std::size_t{1}, w - 1 > 0 ? w - 1 : 1, w, w + 1, std::size_t{150001}}) {
      pairs<T> p;
      for (std::size_t i = 0; i < n; ++i) p.add(static_cast<T>(unit(rng) * 10), static_cast<T>(unit(rng)));
      for (std::size_t i = 0; i < n; i += 97) p.y[i] = std::numeric_limits<T>::infinity();
      const std::vector<T> ref = run(p);
      if (n <= w + 1) {
        for (std::size_t i = 0; i < n; ++i)
          ASSERT_EQ(test::bits(ref[i]), test::bits(run(pairs<T>{{p.y[i]}, {p.x[i]}})[0])) << i << " of " << n;
      }
      for (std::size_t offset : {1, 2, 3}) {
        test::offset_planes<T, 3> buf(n, {offset, offset + 1, (offset * 3) % 4});
        test::assign(buf, 0, p.y);
        test::assign(buf, 1, p.x);
        for (std::size_t threads : {1, 2, 3, 0}) {
          std::span<T> out = buf[2];
          std::fill(out.begin(), out.end(), T(-7));
          atan2<T>(std::span<const T>(buf[0]), std::span<const T>(buf[1]), out, on_target(threads));
          std::size_t differences = 0;
          for (std::size_t i = 0; i < n; ++i) differences += test::bits(out[i]) != test::bits(ref[i]);
          ASSERT_EQ(differences, 0u) << "n = " << n << ", offset " << offset << ", threads " << threads;
        }
      }
    }
  });
}

// out may be y or x itself.
TEST_P(Atan2, InPlaceOverYOrXGivesTheSameBits) {
  test::with_type(GetParam().type, [&]<class T>() {
    std::mt19937_64 rng(44);
    std::uniform_real_distribution<double> unit(-3, 3);
    pairs<T> p;
    for (int i = 0; i < 70001; ++i) p.add(static_cast<T>(unit(rng)), static_cast<T>(unit(rng)));
    const std::vector<T> ref = run(p);
    for (std::size_t threads : {1, 0}) {
      std::vector<T> y = p.y, x = p.x;
      atan2<T>(y, x, std::span<T>(y), on_target(threads));
      std::vector<T> x2 = p.x, y2 = p.y;
      atan2<T>(y2, x2, std::span<T>(x2), on_target(threads));
      std::vector<T> same = p.y;
      atan2<T>(same, same, std::span<T>(same), on_target(threads));  // y, x and out one span
      for (std::size_t i = 0; i < ref.size(); ++i) {
        ASSERT_EQ(test::bits(y[i]), test::bits(ref[i])) << "out = y, " << i;
        ASSERT_EQ(test::bits(x2[i]), test::bits(ref[i])) << "out = x, " << i;
        T want;
        ASSERT_TRUE(annex_f(p.y[i], p.y[i], want));
        ASSERT_EQ(test::bits(same[i]), test::bits(want)) << "atan2(y, y), " << i;
      }
    }
  });
}

TEST_P(Atan2, RejectsBadArgumentsBeforeWriting) {
  test::with_type(GetParam().type, [&]<class T>() {
    constexpr T sentinel = T(-12345.5);
    std::vector<T> y(9, T(0.5)), x(9, T(0.25)), out(9, sentinel);
    auto expect_rejected = [&](std::span<const T> ys, std::span<const T> xs, std::span<T> os, const char* name,
                               const char* what) {
      try {
        atan2<T>(ys, xs, os, on_target());
        ADD_FAILURE() << what << ": accepted";
      } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << what << ": " << e.what();
        EXPECT_NE(std::string(e.what()).find("atan2"), std::string::npos) << what << ": " << e.what();
      }
      for (T v : out) EXPECT_EQ(v, sentinel) << what;
      for (T v : y) EXPECT_EQ(v, T(0.5)) << what;
      for (T v : x) EXPECT_EQ(v, T(0.25)) << what;
    };
    const std::span<const T> y8 = std::span<const T>(y).first(8), x8 = std::span<const T>(x).first(8);
    const std::span<T> o8 = std::span<T>(out).first(8);
    expect_rejected(y8, x8, std::span<T>(out), "out", "out longer");
    expect_rejected(y8, std::span<const T>(x).first(7), o8, "x", "x shorter");
    expect_rejected(y8, x8, std::span<T>(static_cast<T*>(nullptr), 8), "out", "out null");
    expect_rejected(std::span<const T>(static_cast<const T*>(nullptr), 8), x8, o8, "y", "y null");
    expect_rejected(y8, std::span<const T>(static_cast<const T*>(nullptr), 8), o8, "x", "x null");
    expect_rejected(y8, x8, std::span<T>(y).subspan(1, 8), "out", "out shifted over y");
    expect_rejected(y8, x8, std::span<T>(x).subspan(1, 8), "out", "out shifted over x");
    // The exact in-place forms are accepted, and y and x may overlap each other.
    std::vector<T> a(8, T(1));
    atan2<T>(a, std::span<const T>(a), std::span<T>(a), on_target());
    for (T v : a) EXPECT_EQ(v, static_cast<T>(std::numbers::pi / 4));
    std::vector<T> b(9, T(1)), c(8);
    atan2<T>(std::span<const T>(b).first(8), std::span<const T>(b).subspan(1, 8), std::span<T>(c), on_target());
  });
}

// No FE_INVALID, FE_DIVBYZERO or FE_OVERFLOW for any pair of hostile values (signaling NaN, Inf,
// zeros of both signs, denormals, the extremes), serially (the flags) and over threads (trapped:
// TBB workers inherit the caller's floating-point environment, so a raise would be a SIGFPE).
TEST_P(Atan2, RaisesNoFloatingPointException) {
  test::with_type(GetParam().type, [&]<class T>() {
    const std::vector<T> v = special_values<T>();
    pairs<T> p;
    for (int rep = 0; rep < 2000; ++rep)
      for (T y : v)
        for (T x : v) p.add(y, x);
    std::vector<T> out(p.size());
    std::feclearexcept(FE_ALL_EXCEPT);
    atan2<T>(p.y, p.x, out, on_target(1));
    const int raised = std::fetestexcept(FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW);
    EXPECT_EQ(raised, 0) << (raised & FE_INVALID ? " FE_INVALID" : "") << (raised & FE_DIVBYZERO ? " FE_DIVBYZERO" : "")
                         << (raised & FE_OVERFLOW ? " FE_OVERFLOW" : "");
    fenv_t saved;
    fegetenv(&saved);
    feclearexcept(FE_ALL_EXCEPT);
    feenableexcept(FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW);
    atan2<T>(p.y, p.x, out, on_target(0));
    fesetenv(&saved);
  });
}

}  // namespace

// tests/kernels/atan2_domains_<target>.cpp: the number of (y, x) pairs where kernels::atan2 in its
// restricted domains (finite, finite_x_nonnegative, finite_y_nonnegative: the decompositions'
// calls) differs in bits from its general path; `checked` gets the number of pairs compared.
namespace kernel_checks {
std::size_t atan2_domain_mismatches_sse2(std::size_t& checked);
std::size_t atan2_domain_mismatches_avx2(std::size_t& checked);
std::size_t atan2_domain_mismatches_avx512(std::size_t& checked);
}  // namespace kernel_checks

namespace {

TEST(Atan2Domains, RestrictedDomainsGiveTheGeneralPathsBits) {
  for (simd_target t : test::supported_targets()) {
    std::size_t checked = 0, bad = 0;
    if (t == simd_target::sse2) bad = kernel_checks::atan2_domain_mismatches_sse2(checked);
    else if (t == simd_target::avx2) bad = kernel_checks::atan2_domain_mismatches_avx2(checked);
    else if (t == simd_target::avx512) bad = kernel_checks::atan2_domain_mismatches_avx512(checked);
    else continue;  // scalar: std::atan2, no kernel template
    EXPECT_GT(checked, 800000u) << target_name(t);
    EXPECT_EQ(bad, 0u) << target_name(t) << ": " << bad << " of " << checked << " pairs differ";
  }
}

INSTANTIATE_TEST_SUITE_P(Targets, Atan2, testing::ValuesIn(test::supported_targets_and_types()),
                         test::target_and_type_name);

}  // namespace
}  // namespace gimbal
