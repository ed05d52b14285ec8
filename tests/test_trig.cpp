// gimbal::sincos on every target, float and double, against std::sin/std::cos in a wider type:
// ulp error on random, hard (near multiples of pi/2), special and huge arguments; NaN and Inf;
// tails; lane independence; thread counts; argument checks. The bound is trig.hpp's, per target
// (tests/ulp.hpp), in real-valued ulps against a wider reference: std::sin / std::cos in double for
// float results, in long double for double results. The largest error seen is printed.
#include <gtest/gtest.h>

#include <algorithm>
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

class Sincos : public testing::TestWithParam<test::target_and_type> {
 protected:
  exec on_target(std::size_t threads = 1) const {
    exec options;
    options.target = GetParam().target;
    options.threads = threads;
    return options;
  }
  template <class T>
  void run(const std::vector<T>& x, std::vector<T>& s, std::vector<T>& c, std::size_t threads = 1) const {
    s.assign(x.size(), T(-7));
    c.assign(x.size(), T(-7));
    sincos<T>(x, s, c, on_target(threads));
  }
  // Every result within the target's bound; returns the largest error seen, in ulps. `what` names
  // the input set.
  template <class T>
  double check_ulp(const std::vector<T>& x, const char* what) const {
    using W = std::conditional_t<sizeof(T) == 4, double, long double>;
    const double bound = ulp::sincos_bound(GetParam().target);
    std::vector<T> s, c;
    run(x, s, c);
    double worst = 0;
    std::size_t failures = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const W xw = x[i];
      const W want_s = std::sin(xw), want_c = std::cos(xw);
      // A NaN reference (x NaN or infinite) wants a NaN result; a NaN anywhere else fails.
      const auto err = [](T got, W want) {
        if (std::isnan(want) || std::isnan(got)) return std::isnan(want) && std::isnan(got) ? 0.0 : INFINITY;
        return ulp::error<T, W>(got, want);
      };
      const double es = err(s[i], want_s), ec = err(c[i], want_c);
      worst = std::max({worst, es, ec});
      if (!(es <= bound && ec <= bound) && failures++ < 5)
        ADD_FAILURE() << target_name(GetParam().target) << " " << test::type_name<T>() << ", " << what << ": x = "
                      << std::hexfloat << x[i] << std::defaultfloat << " (" << x[i] << "): sin " << s[i] << " vs "
                      << static_cast<double>(want_s) << " (" << es << " ulp), cos " << c[i] << " vs "
                      << static_cast<double>(want_c) << " (" << ec << " ulp), bound " << bound << " ulp";
    }
    EXPECT_EQ(failures, 0u) << what;
    std::printf("[ measured ] sincos %s %s, %s: max %.3f ulp over %zu arguments\n",
                std::string(target_name(GetParam().target)).c_str(), test::type_name<T>(), what, worst, x.size());
    return worst;
  }
};

TEST_P(Sincos, WithinDocumentedUlpUpTo1e4) {
  test::with_type(GetParam().type, [&]<class T>() {
    std::mt19937_64 rng(31);
    std::uniform_real_distribution<double> small(-std::numbers::pi, std::numbers::pi), wide(-1e4, 1e4);
    std::vector<T> x;
    for (int i = 0; i < 100000; ++i) x.push_back(static_cast<T>(i % 2 ? small(rng) : wide(rng)));
    check_ulp(x, "random |x| <= 1e4");
  });
}

// The hard cases of a Cody-Waite reduction: the representable values nearest k*pi/2 (where the
// result is tiny and its ulp too), with their neighbours, over the whole fast range and past it.
TEST_P(Sincos, WithinDocumentedUlpNearMultiplesOfHalfPi) {
  test::with_type(GetParam().type, [&]<class T>() {
    const long k_max = std::is_same_v<T, float> ? 6000 : 700000;  // past fast_limit in both types
    const long step = std::is_same_v<T, float> ? 1 : 61;
    std::vector<T> x;
    for (long k = -k_max; k <= k_max; k += step) {
      const T centre = static_cast<T>(static_cast<double>(k) * (std::numbers::pi / 2));
      T down = centre, up = centre;
      x.push_back(centre);
      for (int j = 0; j < 2; ++j) {
        down = std::nextafter(down, -std::numeric_limits<T>::infinity());
        up = std::nextafter(up, std::numeric_limits<T>::infinity());
        x.push_back(down);
        x.push_back(up);
      }
    }
    check_ulp(x, "nearest k*pi/2 and neighbours");
  });
}

// Log-uniform over every magnitude, from subnormal to the largest finite value, both signs.
TEST_P(Sincos, WithinDocumentedUlpAtEveryMagnitude) {
  test::with_type(GetParam().type, [&]<class T>() {
    std::mt19937_64 rng(32);
    const double lo = std::log2(static_cast<double>(std::numeric_limits<T>::denorm_min()));
    const double hi = std::log2(static_cast<double>(std::numeric_limits<T>::max()));
    std::uniform_real_distribution<double> exponent(lo, hi);
    std::vector<T> x;
    for (int i = 0; i < 50000; ++i) {
      const T v = static_cast<T>(std::exp2(exponent(rng)));
      x.push_back(i % 2 ? v : -v);
    }
    check_ulp(x, "log-uniform over all magnitudes");
    std::vector<T> huge;
    const double big_lo = std::is_same_v<T, float> ? 13.0 : 20.0;  // past the fast path's limit
    std::uniform_real_distribution<double> big(big_lo, hi);
    for (int i = 0; i < 20000; ++i) huge.push_back(static_cast<T>(std::exp2(big(rng))));
    check_ulp(huge, "huge (beyond the Cody-Waite range)");
  });
}

TEST_P(Sincos, WithinDocumentedUlpAtSpecialValues) {
  test::with_type(GetParam().type, [&]<class T>() {
    using L = std::numeric_limits<T>;
    std::vector<double> values = {0.0,    L::denorm_min(), L::min(), 1e-30, 1e-10, 1e-4, 0.5,     1.0,
                                  std::numbers::pi / 4, std::numbers::pi / 2, std::numbers::pi, 2 * std::numbers::pi,
                                  100.0,  8191.0, 8192.0,  8192.5,   8193.0, 1048575.0, 1048576.0, 1048577.0,
                                  1e6,    1e7,    1e15,    1e30,     3e38,   L::max()};
    if constexpr (std::is_same_v<T, double>) values.insert(values.end(), {1e100, 1e300, 1.7e308});
    std::vector<T> x;
    for (double v : values) {
      const T t = static_cast<T>(v);
      x.push_back(t);
      x.push_back(-t);
      x.push_back(std::nextafter(t, L::infinity()));
      x.push_back(std::nextafter(t, T(0)));
    }
    check_ulp(x, "special values");
  });
}

TEST_P(Sincos, NaNAndInfinityGiveNaN) {
  test::with_type(GetParam().type, [&]<class T>() {
    using L = std::numeric_limits<T>;
    const std::vector<T> x = {L::quiet_NaN(), L::infinity(), -L::infinity(), -L::quiet_NaN(), L::signaling_NaN(),
                              T(0.5),         L::infinity()};
    std::vector<T> s, c;
    run(x, s, c);
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (x[i] == T(0.5)) continue;
      EXPECT_TRUE(std::isnan(s[i])) << "sin(" << x[i] << ") = " << s[i];
      EXPECT_TRUE(std::isnan(c[i])) << "cos(" << x[i] << ") = " << c[i];
    }
    EXPECT_FALSE(std::isnan(s[5]) || std::isnan(c[5])) << "a NaN neighbour leaked into a finite lane";
  });
}

// Every size from 0 to 3W+2 (whole batches and every tail length) and a value's bits do not depend
// on the size, the position, or the neighbours: the same value at every lane position, next to
// huge, infinite and NaN neighbours, gives the bits it gives alone.
TEST_P(Sincos, LanesAreIndependentOfPositionSizeAndNeighbours) {
  test::with_type(GetParam().type, [&]<class T>() {
    using L = std::numeric_limits<T>;
    const std::size_t w = test::width_of<T>(GetParam().target);
    const std::vector<T> probes = {T(0.7),  T(-2.5), T(1e-3), static_cast<T>(std::numbers::pi / 2), T(9000), T(1e6),
                                   T(3e37), L::denorm_min()};
    const std::vector<T> neighbours = {T(1e30), L::infinity(), L::quiet_NaN(), T(-3e37), T(0.25), -L::infinity(),
                                       T(8193), T(-1e6)};
    auto alone = [&](T v) {
      std::vector<T> s, c;
      run(std::vector<T>{v}, s, c);
      return std::pair{test::bits(s[0]), test::bits(c[0])};
    };
    for (T v : probes) {
      const auto want = alone(v);
      for (std::size_t n = 1; n <= 3 * w + 2; ++n)
        for (std::size_t pos = 0; pos < n; ++pos)
          for (int pattern = 0; pattern < 2; ++pattern) {
            std::vector<T> x(n);
            for (std::size_t i = 0; i < n; ++i)
              x[i] = pattern == 0 ? neighbours[i % neighbours.size()] : T(0.1) * static_cast<T>(i);
            x[pos] = v;
            std::vector<T> s, c;
            run(x, s, c);
            ASSERT_EQ(test::bits(s[pos]), want.first) << "sin(" << v << ") at " << pos << " of " << n;
            ASSERT_EQ(test::bits(c[pos]), want.second) << "cos(" << v << ") at " << pos << " of " << n;
          }
    }
    std::vector<T> s, c;
    run(std::vector<T>{}, s, c);  // n = 0 is fine
  });
}

TEST_P(Sincos, ThreadCountsGiveIdenticalBits) {
  test::with_type(GetParam().type, [&]<class T>() {
    std::mt19937_64 rng(33);
    std::uniform_real_distribution<double> wide(-1e5, 1e5);
    std::vector<T> x(150001);
    for (auto& v : x) v = static_cast<T>(wide(rng));
    for (std::size_t i = 0; i < x.size(); i += 101) x[i] = static_cast<T>(1e30);
    std::vector<T> s1, c1;
    run(x, s1, c1, 1);
    for (std::size_t threads : {2, 0, 3}) {
      std::vector<T> s, c;
      run(x, s, c, threads);
      std::size_t differences = 0;
      for (std::size_t i = 0; i < x.size(); ++i)
        differences += test::bits(s[i]) != test::bits(s1[i]) || test::bits(c[i]) != test::bits(c1[i]);
      EXPECT_EQ(differences, 0u) << "threads = " << threads;
    }
  });
}

TEST_P(Sincos, RejectsBadArgumentsBeforeWriting) {
  test::with_type(GetParam().type, [&]<class T>() {
    constexpr T sentinel = T(-12345.5);
    std::vector<T> x(8, T(0.5)), s(9, sentinel), c(9, sentinel);
    auto expect_rejected = [&](std::span<const T> xs, std::span<T> ss, std::span<T> cs, const char* name,
                               const char* what) {
      try {
        sincos<T>(xs, ss, cs, on_target());
        ADD_FAILURE() << what << ": accepted";
      } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << what << ": " << e.what();
      }
      for (T v : s) EXPECT_EQ(v, sentinel) << what;
      for (T v : c) EXPECT_EQ(v, sentinel) << what;
      for (T v : x) EXPECT_EQ(v, T(0.5)) << what;
    };
    const std::span<T> s8 = std::span<T>(s).first(8), c8 = std::span<T>(c).first(8);
    expect_rejected(x, std::span<T>(s), c8, "sin_out", "sin_out longer");
    expect_rejected(x, s8, std::span<T>(c).first(7), "cos_out", "cos_out shorter");
    expect_rejected(x, std::span<T>(static_cast<T*>(nullptr), 8), c8, "sin_out", "sin_out null");
    expect_rejected(std::span<const T>(static_cast<const T*>(nullptr), 8), s8, c8, "x", "x null");
    expect_rejected(x, s8, std::span<T>(s).subspan(1, 8), "cos_out", "cos_out overlapping sin_out");
    expect_rejected(x, std::span<T>(x), c8, "sin_out", "sin_out over x");
    expect_rejected(x, s8, std::span<T>(x).subspan(0, 8), "cos_out", "cos_out over x");
  });
}

INSTANTIATE_TEST_SUITE_P(Targets, Sincos, testing::ValuesIn(test::supported_targets_and_types()),
                         test::target_and_type_name);

}  // namespace
}  // namespace gimbal
