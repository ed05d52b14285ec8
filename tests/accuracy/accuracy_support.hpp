// Shared by the accuracy tests: ulp distances and the per-target tallies they print.
#pragma once

#include <cmath>

#include "gimbal/exec.hpp"
#include <cstdio>
#include <limits>
#include <mutex>
#include <string>

namespace gimbal::accuracy {

// |got - ref| in units in the last place of T at ref (ref in a wider type). Below the normal range
// the ulp is T's smallest denormal.
template <class T, class R>
double ulp_error(T got, R ref) {
  int e;
  std::frexp(static_cast<double>(std::fabs(ref)), &e);  // |ref| = m 2^e, m in [1/2, 1)
  if (e < std::numeric_limits<T>::min_exponent) e = std::numeric_limits<T>::min_exponent;
  const R ulp = std::ldexp(R(1), e - std::numeric_limits<T>::digits);
  return static_cast<double>(std::fabs(static_cast<R>(got) - ref) / ulp);
}

// Largest error seen, where, and how many results were above 0.5 and 1 ulp.
struct tally {
  double max_ulp = 0;
  double worst_x = 0;
  unsigned long long above_half = 0, above_one = 0, count = 0;
  void add(double err, double x) {
    ++count;
    if (err > 0.5) ++above_half;
    if (err > 1.0) ++above_one;
    if (err > max_ulp || std::isnan(err)) max_ulp = std::isnan(err) ? INFINITY : err, worst_x = x;
  }
  void merge(const tally& o) {
    if (o.max_ulp > max_ulp) max_ulp = o.max_ulp, worst_x = o.worst_x;
    above_half += o.above_half, above_one += o.above_one, count += o.count;
  }
};

inline void print_row(const std::string& target, const char* fn, const tally& t) {
  std::printf("%-8s %-4s max %.4f ulp at x = %-26a (%.9g)  >0.5 ulp: %llu  >1 ulp: %llu  of %llu\n", target.c_str(),
              fn, t.max_ulp, t.worst_x, t.worst_x, t.above_half, t.above_one, t.count);
}

}  // namespace gimbal::accuracy

namespace gimbal::accuracy {

// The bounds documented in include/gimbal/trig.hpp, per target: SSE2 has no fused multiply-add
// (its reduction and polynomial round more often), the others do. `override_ulp` >= 0 replaces them.
inline double documented_bound(gimbal::simd_target t, double override_ulp) {
  if (override_ulp >= 0) return override_ulp;
  return t == gimbal::simd_target::sse2 ? 2.5 : 1.6;
}

}  // namespace gimbal::accuracy
