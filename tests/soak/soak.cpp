// Soak: for --seconds S, several caller threads (each also using TBB inside the calls) make random
// calls -- euler_to_matrix, sincos, rotate_packed, rotate_euler -- with random sizes (up to past the
// threading threshold), conventions, targets, thread counts, alignments and values (NaN, Inf,
// huge, denormal included), and check every element of every result against the reference.
// Prints the number of calls and elements; exits 1 at the first wrong element.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "gimbal/gimbal.hpp"
#include "gimbal/points.hpp"

namespace {

using namespace gimbal;

std::atomic<bool> failed{false};
std::atomic<unsigned long long> calls{0}, elements{0};

void fail(const std::string& what) {
  if (!failed.exchange(true)) std::fprintf(stderr, "soak: %s\n", what.c_str());
}

template <class T>
T random_value(std::mt19937_64& rng) {
  using L = std::numeric_limits<T>;
  const unsigned kind = rng() % 100;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  if (kind < 85) return static_cast<T>(8.0 * u(rng));
  if (kind < 92) return static_cast<T>(std::ldexp(u(rng), static_cast<int>(rng() % (sizeof(T) == 4 ? 127 : 1023))));
  const T special[] = {L::quiet_NaN(), L::infinity(), -L::infinity(), L::denorm_min(), L::max(), T(1e30), -T(0)};
  return special[rng() % 7];
}

std::size_t random_size(std::mt19937_64& rng) {
  const unsigned kind = rng() % 10;
  if (kind < 5) return rng() % 64;
  if (kind < 8) return rng() % 5000;
  return 16384 + rng() % 60000;
}

template <class T>
void one_call(std::mt19937_64& rng, const std::vector<simd_target>& targets) {
  const std::size_t n = random_size(rng), off = rng() % 8;
  const simd_target target = targets[rng() % targets.size()];
  const std::size_t thread_choices[] = {0, 1, 2};
  const exec options{.threads = thread_choices[rng() % 3], .target = target,
                     .streaming_min_bytes = rng() % 4 == 0 ? 0 : exec::use_default_streaming};
  const convention& conv = convention::all()[rng() % 24];
  const double bound = sizeof(T) == 4 ? 1e-6 : 1e-14;
  std::vector<T> a(n + off), b(n + off), c(n + off);
  for (std::size_t i = 0; i < n + off; ++i) a[i] = random_value<T>(rng), b[i] = random_value<T>(rng), c[i] = random_value<T>(rng);
  const std::span<const T> sa(a.data() + off, n), sb(b.data() + off, n), sc(c.data() + off, n);
  auto finite = [&](std::size_t i) { return std::isfinite(sa[i]) && std::isfinite(sb[i]) && std::isfinite(sc[i]); };
  const std::string where = std::string(target_name(target)) + " " + conv.name() + " n=" + std::to_string(n);
  switch (rng() % 4) {
    case 0: {
      matrix_buffer<T> m(n);
      euler_to_matrix<T>(conv, sa, sb, sc, m.planes(), options);
      for (std::size_t i = 0; i < n; ++i) {
        const auto ref = reference::euler_to_matrix(conv, sa[i], sb[i], sc[i]);
        for (int e = 0; e < 9; ++e) {
          const T got = m[e][i];
          if (finite(i) ? !(std::fabs(got - ref[e]) <= bound) : !std::isnan(got))
            return fail("euler_to_matrix " + where + " element " + std::to_string(i));
        }
      }
      break;
    }
    case 1: {
      std::vector<T> s(n), co(n);
      sincos<T>(sa, s, co, options);
      for (std::size_t i = 0; i < n; ++i) {
        const double x = sa[i];
        // 1.6 ulp (include/gimbal/trig.hpp) plus the reference's own rounding: checked as absolute
        // error against 3 ulp of 1, enough to catch a misplaced or wrong element.
        const double tol = 3 * std::numeric_limits<T>::epsilon();
        if (std::isfinite(x) ? !(std::fabs(s[i] - std::sin(x)) <= tol && std::fabs(co[i] - std::cos(x)) <= tol)
                             : !(std::isnan(s[i]) && std::isnan(co[i])))
          return fail("sincos " + where + " element " + std::to_string(i));
      }
      break;
    }
    default: {
      // Points: a rotation from the reference, applied to points in [-8, 8]^3 (or the angles per point).
      std::vector<T> xyz(3 * n), out(3 * n);
      std::uniform_real_distribution<double> u(-8.0, 8.0);
      for (auto& v : xyz) v = static_cast<T>(u(rng));
      const bool fused = rng() % 2;
      std::array<T, 9> R;
      const auto r64 = reference::euler_to_matrix(conv, 0.3, -1.2, 2.0);
      for (int e = 0; e < 9; ++e) R[e] = static_cast<T>(r64[e]);
      if (fused) rotate_euler<T>(conv, sa, sb, sc, xyz, out, options);
      else rotate_packed<T>(R, xyz, out, options);
      for (std::size_t i = 0; i < n; ++i) {
        reference::matrix3 m;
        if (fused) m = reference::euler_to_matrix(conv, sa[i], sb[i], sc[i]);
        else for (int e = 0; e < 9; ++e) m[e] = R[e];
        const double p[3] = {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
        const double norm = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        for (int row = 0; row < 3; ++row) {
          const double ref = m[3 * row] * p[0] + m[3 * row + 1] * p[1] + m[3 * row + 2] * p[2];
          const T got = out[3 * i + row];
          // include/gimbal/points.hpp: 2e-7 |p| (float), 5e-16 |p| (double) given R; the fused call
          // adds the matrix's own error (1e-6 / 1e-14 per entry, times |p|).
          const double tol = (fused ? 3 * bound : 0) * norm + (sizeof(T) == 4 ? 2e-7 : 5e-16) * norm + 1e-30;
          if (fused && !finite(i) ? !std::isnan(got) : !(std::fabs(got - ref) <= tol))
            return fail(std::string(fused ? "rotate_euler " : "rotate_packed ") + where + " point " + std::to_string(i));
        }
      }
    }
  }
  calls.fetch_add(1, std::memory_order_relaxed);
  elements.fetch_add(n, std::memory_order_relaxed);
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 10;
  unsigned callers = 2;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::string(argv[i]) == "--seconds") seconds = std::strtod(argv[i + 1], nullptr);
    else if (std::string(argv[i]) == "--callers") callers = static_cast<unsigned>(std::strtoul(argv[i + 1], nullptr, 10));
  }
  std::vector<simd_target> targets;
  for (simd_target t : compiled_targets())
    if (target_supported(t)) targets.push_back(t);
  targets.push_back(simd_target::automatic);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  std::vector<std::thread> threads;
  for (unsigned k = 0; k < callers; ++k)
    threads.emplace_back([&, k] {
      std::mt19937_64 rng(0x5eed + k * 7919 + static_cast<unsigned>(std::time(nullptr)));
      try {
        while (!failed && std::chrono::steady_clock::now() < deadline) {
          if (rng() % 2) one_call<float>(rng, targets);
          else one_call<double>(rng, targets);
        }
      } catch (const std::exception& e) {
        fail(std::string("exception: ") + e.what());
      }
    });
  for (auto& t : threads) t.join();
  std::printf("soak: %llu calls, %llu elements, %u caller threads, %.0f s: %s\n", calls.load(), elements.load(), callers,
              seconds, failed ? "FAILED" : "all results checked");
  return failed ? 1 : 0;
}
