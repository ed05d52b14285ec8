// euler_to_matrix: gimbal's kernel on every supported target, against the scalar reference, a naive
// std::sin/std::cos loop, Eigen, GLM and the memcpy of the same bytes, all yaw-pitch-roll ("ZYX").
//
// Names: matrix/TYPE/IMPL/threads:T/N:N with IMPL one of
//   avx512 avx2 sse2 scalar   gimbal::euler_to_matrix(yaw_pitch_roll, ..., exec{threads, target})
//   avx512-stream, -nostream  the best target with streaming stores forced on / off (N >= 10^6)
//   avx512-pages, -stream-pages, -nostream-pages   the same three with page-aligned output planes
//   reference                 gimbal::reference::euler_to_matrix per element (double), stored as TYPE
//   naive eigen glm           the peers (peers.hpp), split over the same threads
//   memcpy                    memcpy of the same traffic, 48 B (float) / 96 B (double) per orientation (a
//                             reference column; the ceilings of the r3w9 shape are the memory bound)
// --gimbal_quick: N = 1000, 32768, 10^7, and no slow rows (scalar, reference, peers) above 10^5.
// Traffic per orientation: 3 angles read + 9 entries written = 12 * sizeof(T) bytes.
#include <cstdint>
#include <string>

#include "common.hpp"
#include "peers.hpp"

namespace gimbal_bench {

namespace {

constexpr std::string_view family = "matrix";

// Float entries are within 1e-6 of the reference (the kernel's contract); the peers' float
// arithmetic is a little worse, so the check allows 1e-5: it catches a wrong formula, not ulps.
template <class T>
constexpr double tolerance = sizeof(T) == 4 ? 1e-5 : 1e-13;

// The common body: angles and output from the cache (set up outside the timing), one warm-up call checked
// against the reference, then the timed loop.
//
// The output is a matrix_buffer<T> (what users get from gimbal; its planes are 64-byte aligned and,
// at N = 10^7, 4e7 B apart: at different offsets within a 4 KiB page), or with `paged` nine planes
// that each start on a 4 KiB page. The layouts behave differently with streaming stores (measured
// here: non-temporal stores lost 0.66-0.77x on the first and won 1.06-1.31x on the second), so
// the "-pages" rows show the second.
template <class T>
gimbal::matrix_planes<T> paged_planes(std::size_t n) {
  const std::size_t stride = (n + 1023) / 1024 * 1024;
  auto& pool = cached_output<T, 1, 5>(9 * stride + 4096 / sizeof(T));
  T* const base = reinterpret_cast<T*>((reinterpret_cast<std::uintptr_t>(pool[0].data()) + 4095) / 4096 * 4096);
  gimbal::matrix_planes<T> planes;
  for (std::size_t e = 0; e < 9; ++e) planes[e] = std::span<T>(base + e * stride, n);
  return planes;
}

template <class T, class Call>
void run_matrix(benchmark::State& state, std::size_t n, const Call& call, bool paged = false) {
  const auto& angles = cached_angles<T>(n);
  const gimbal::matrix_planes<T> planes = paged ? paged_planes<T>(n) : cached_output<T, 9>(n).planes();
  call(angles, planes);
  if (const double error = max_error_vs_reference(gimbal::yaw_pitch_roll, angles, planes); !(error <= tolerance<T>)) {
    state.SkipWithError(("differs from the reference by " + std::to_string(error)).c_str());
    return;
  }
  timed_loop(state, n * 12 * sizeof(T), [&] {
    call(angles, planes);
    benchmark::DoNotOptimize(planes[0].data());
  });
  set_rates(state, n, 3 * sizeof(T), 9 * sizeof(T));
}

template <class T>
void register_type(std::size_t threads, std::size_t n, bool peers) {
  const char* type = type_name<T>();
  using angles_t = gimbal::vec3_buffer<T>;
  using planes_t = gimbal::matrix_planes<T>;

  // --gimbal_quick keeps the slow rows (about 30 M orientations/s or less: the scalar target, the
  // reference and the peers) to the in-cache sizes, where the naive-loop bar is measured.
  const bool slow_rows = !quick() || n <= 100000;
  for (gimbal::simd_target target : supported_targets()) {
    if (target == gimbal::simd_target::scalar && !slow_rows) continue;
    const gimbal::exec options = exec_for(threads, target);
    add(family, type, gimbal::target_name(target), threads, n, [=](benchmark::State& state) {
      run_matrix<T>(state, n, [&](const angles_t& angles, const planes_t& planes) {
        gimbal::euler_to_matrix<T>(gimbal::yaw_pitch_roll, angles[0], angles[1], angles[2], planes, options);
      });
    });
  }

  // The streaming-store choice, forced both ways on the best target where it matters (outputs far
  // beyond L2): "-stream" always streams, "-nostream" never, the plain row uses the default
  // threshold (exec::use_default_streaming).
  // "-pages": the same three on page-aligned output planes (see run_matrix).
  if (n >= 1000000 && !supported_targets().empty()) {
    const gimbal::simd_target best = supported_targets().back();
    for (const bool paged : {false, true})
      for (const int stream : {1, 0, -1}) {  // forced on, forced off, the default
        if (stream < 0 && !paged) continue;   // the plain row above
        gimbal::exec options = exec_for(threads, best);
        if (stream >= 0) options.streaming_min_bytes = stream ? 0 : static_cast<std::size_t>(-1);
        const std::string impl = std::string(gimbal::target_name(best)) +
                                 (stream > 0 ? "-stream" : stream == 0 ? "-nostream" : "") + (paged ? "-pages" : "");
        add(family, type, impl, threads, n, [=](benchmark::State& state) {
          run_matrix<T>(
              state, n,
              [&](const angles_t& angles, const planes_t& planes) {
                gimbal::euler_to_matrix<T>(gimbal::yaw_pitch_roll, angles[0], angles[1], angles[2], planes, options);
              },
              paged);
        });
      }
  }

  if (slow_rows) {
    add(family, type, "reference", threads, n, [=](benchmark::State& state) {
      run_matrix<T>(state, n, [&](const angles_t& angles, const planes_t& planes) {
        run_split(threads, n, [&](std::size_t begin, std::size_t end) {
          for (std::size_t i = begin; i < end; ++i) {
            const auto m = gimbal::reference::euler_to_matrix(gimbal::yaw_pitch_roll, angles[0][i], angles[1][i],
                                                              angles[2][i]);
            for (std::size_t e = 0; e < 9; ++e) planes[e][i] = static_cast<T>(m[e]);
          }
        });
      });
    });
  }

  if (peers && slow_rows) {
    using peer_fn = void (*)(const T*, const T*, const T*, T* const[9], std::size_t, std::size_t);
    const std::pair<const char*, peer_fn> list[] = {
        {"naive", &peers::naive_ypr}, {"eigen", &peers::eigen_ypr}, {"glm", &peers::glm_ypr}};
    for (const auto& [impl, fn] : list) {
      add(family, type, impl, threads, n, [=, fn = fn](benchmark::State& state) {
        run_matrix<T>(state, n, [&](const angles_t& angles, const planes_t& planes) {
          T* out[9];
          for (std::size_t e = 0; e < 9; ++e) out[e] = planes[e].data();
          run_split(threads, n, [&](std::size_t begin, std::size_t end) {
            fn(angles[0].data(), angles[1].data(), angles[2].data(), out, begin, end);
          });
        });
      });
    }
  }

  register_memcpy(family, type, 3 * sizeof(T), 9 * sizeof(T), threads, n);
}

void register_matrix() {
  const bool peers = peers_supported();
  for (std::size_t n : sizes({1000, 10000, 32768, 100000, 1000000, 10000000}, {1000, 32768, 10000000}))
    for (std::size_t threads : thread_counts()) {
      register_type<float>(threads, n, peers);
      register_type<double>(threads, n, peers);
    }
}

}  // namespace

GIMBAL_BENCH_REGISTER(register_matrix);

}  // namespace gimbal_bench
