// Shared helpers for gimbal's benchmarks (one binary, gimbal_bench; main() is in common.cpp).
//
// How a bench_<family>.cpp uses them (bench_matrix.cpp is the worked example):
//
//   static void register_points() {                       // called by main(), after flag parsing
//     for (std::size_t n : gimbal_bench::sizes({1000, 1000000, 10000000}, {1000000, 10000000}))
//       for (std::size_t threads : gimbal_bench::thread_counts()) {
//         gimbal_bench::add("points_packed", "float", "eigen", threads, n, [=](benchmark::State& s) { ... });
//         gimbal_bench::register_memcpy("points_packed", "float", 12, 12, threads, n);  // read, written
//       }
//   }
//   GIMBAL_BENCH_REGISTER(register_points);
//
// Naming. Every benchmark is "FAMILY/TYPE/IMPL/threads:T/N:N" (see name()); tools/report/report.py
// groups rows by FAMILY/TYPE/threads/N and computes the ratios of each IMPL against the impls named
// "memcpy", "naive", "reference", "eigen", "glm" (and anything else in the same group), so a new
// family only has to follow the naming. gimbal's own impls are named after the target
// ("avx512", "avx2", "sse2", "scalar"); the active (automatic) target is in the JSON context.
//
// Rates. set_rates() reports items/s and bytes/s, bytes counted as memory traffic, read + write,
// per item: euler_to_matrix is 48 B per orientation in float (3 angles in = 12 B read, 9 entries
// out = 36 B written), 96 B in double; a packed point rotation 24 B (float, 12 + 12). Give the
// split (set_rates(state, n, read, written)) so the report knows the kernel's shape.
//
// Ceilings. register_memcpy() adds the familiar memcpy of the same traffic (a reference column) and
// asks for the memory ceilings of the row's shape (ceilings.cpp): plain loops reading and writing
// planes in the kernel's read:write proportion, with normal and with non-temporal stores, on the
// same thread count, interleaved with the kernels in the same run. They are registered for rows
// of at least ceiling_min_bytes of traffic per call (memory, not cache); the report divides the
// kernel's bytes/s by the best ceiling of its shape.
//
// Threads. thread_counts() is {1, all cores}. For gimbal's calls use exec_for(): "all cores" is
// exec{.threads = 0}, the default users get. Peers, the memcpy reference and the ceilings are split with
// run_split() over the same number of TBB threads.
//
// Timing. add() measures one-thread benchmarks in the calling thread's CPU time (everything runs on
// it, and other processes' load does not inflate it) and multi-threaded ones in real (wall-clock)
// time, since the work runs on TBB workers (their names end in "/real_time"). Each
// body should call the measured function once before the timed loop (arenas, page faults, lazy
// dispatch), then per iteration call it, then benchmark::DoNotOptimize on an output pointer and
// benchmark::ClobberMemory() so the stores must happen.
#pragma once

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <initializer_list>
#include <map>
#include <numbers>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include "gimbal/gimbal.hpp"

namespace gimbal_bench {

// ---- registration and run configuration -------------------------------------------------------

// Adds a function that registers benchmarks; main() calls each after parsing flags. Use through
// GIMBAL_BENCH_REGISTER(fn) at namespace scope in a bench_*.cpp.
int add_registration(void (*fn)());
#define GIMBAL_BENCH_REGISTER(fn) \
  [[maybe_unused]] static const int gimbal_bench_registered_##fn = ::gimbal_bench::add_registration(&fn)

// True when run with --gimbal_quick (tools/bench-report --quick): fewer sizes.
bool quick();

// `full`, or `quick_sizes` under --gimbal_quick. --gimbal_sizes=1000,32768 overrides both.
std::vector<std::size_t> sizes(std::initializer_list<std::size_t> full, std::initializer_list<std::size_t> quick_sizes);

// All cores (TBB's default concurrency) and the thread counts to benchmark: {1, all_cores()}
// (just {1} on one core).
std::size_t all_cores();
std::vector<std::size_t> thread_counts();

// gimbal's targets that are compiled in and that this CPU runs, best last.
std::vector<gimbal::simd_target> supported_targets();

// Whether the peer code (peers_*.cpp, built with GIMBAL_BENCH_PEER_ARCH) can run on this CPU.
// When false, do not register peer benchmarks (main() says so on stderr and in the JSON context).
bool peers_supported();

// "FAMILY/TYPE/IMPL/threads:T/N:N".
std::string name(std::string_view family, std::string_view type, std::string_view impl, std::size_t threads,
                 std::size_t n);

// Adds `body` under name(...), timed as said above. main() hands the benchmarks to Google Benchmark
// after every family has added its own: each once, in the order added, or in the order of a
// schedule (--gimbal_schedule=FILE: one name a line, a name as often as it is listed, each line one
// repetition; tools/bench-report writes it so that the pairs a goal divides run back to back).
void add(std::string_view family, std::string_view type, std::string_view impl, std::size_t threads, std::size_t n,
         std::function<void(benchmark::State&)> body);

template <class T>
constexpr const char* type_name() noexcept {
  return sizeof(T) == 4 ? "float" : "double";
}

// exec for a gimbal call on `threads` threads (all_cores() -> 0, the default) and a target.
gimbal::exec exec_for(std::size_t threads, gimbal::simd_target target = gimbal::simd_target::automatic);

// ---- the timed loop ---------------------------------------------------------------------------

// Calls of at least this much traffic (read + written bytes) are each timed as well: far beyond the
// caches, a millisecond or more, where two reads of the steady clock (about 40 ns) are nothing.
constexpr std::size_t per_call_min_bytes = std::size_t{1} << 24;

// Every row's timed loop: Google Benchmark's, and for calls of at least per_call_min_bytes of
// `traffic` each call's own wall time, the fastest of which goes to the counter "gimbal_best_s"
// (set_rates turns it into "gimbal_best_items_per_second"). This VM's memory slows for fractions of
// a second: such a dip slows some calls of a repetition, and its mean, but seldom its fastest
// call, so the report divides a large kernel's fastest call by its ceiling's (as STREAM reports
// the best of its trials). `call` is one call with its DoNotOptimize; the loop clobbers memory.
template <class Call>
void timed_loop(benchmark::State& state, std::size_t traffic, const Call& call) {
  if (traffic < per_call_min_bytes) {
    for (auto _ : state) {
      call();
      benchmark::ClobberMemory();
    }
    return;
  }
  double best = 1e300;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    call();
    benchmark::ClobberMemory();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  state.counters["gimbal_best_s"] = best;
}

// ---- counters ---------------------------------------------------------------------------------

// items/s = items_per_iteration per iteration; bytes/s = items * bytes_per_item (traffic, read +
// write). Also sets the counters "N" and "bytes_per_item" so the JSON states what was counted.
void set_rates(benchmark::State& state, std::size_t items_per_iteration, std::size_t bytes_per_item);
// The same, with the traffic split into bytes read and bytes written per item (counters
// "read_bytes_per_item" and "write_bytes_per_item" as well): the report matches the kernel with
// the ceiling of the same read:write proportion.
void set_rates(benchmark::State& state, std::size_t items_per_iteration, std::size_t read_bytes_per_item,
               std::size_t write_bytes_per_item);

// ---- data -------------------------------------------------------------------------------------

// Deterministic uniform numbers in [lo, hi) from splitmix64(seed): the same on every machine and
// standard library. Runs serially; fine up to 10^8 elements.
void fill_uniform(std::span<float> out, double lo, double hi, std::uint64_t seed);
void fill_uniform(std::span<double> out, double lo, double hi, std::uint64_t seed);

// Yaw in [-pi, pi), pitch in [-pi/2, pi/2), roll in [-pi, pi): the ordinary angles of real data.
// planes 0, 1, 2 = a, b, c of yaw_pitch_roll.
template <class T>
gimbal::vec3_buffer<T> make_angles(std::size_t n, std::uint64_t seed = 1) {
  gimbal::vec3_buffer<T> angles(n);
  constexpr double pi = std::numbers::pi;
  fill_uniform(angles[0], -pi, pi, seed);
  fill_uniform(angles[1], -pi / 2, pi / 2, seed + 1);
  fill_uniform(angles[2], -pi, pi, seed + 2);
  return angles;
}

// Points with coordinates in [-extent, extent), SoA planes x, y, z.
template <class T>
gimbal::vec3_buffer<T> make_points(std::size_t n, double extent = 100.0, std::uint64_t seed = 11) {
  gimbal::vec3_buffer<T> points(n);
  for (std::size_t p = 0; p < 3; ++p) fill_uniform(points[p], -extent, extent, seed + p);
  return points;
}

// An aligned flat array of `count` elements, uniform in [-extent, extent): e.g. packed xyz points
// (count = 3 n) or interleaved vertices (viewed through std::as_writable_bytes).
template <class T>
gimbal::soa_buffer<T, 1> make_array(std::size_t count, double extent = 100.0, std::uint64_t seed = 21) {
  gimbal::soa_buffer<T, 1> array(count);
  fill_uniform(array[0], -extent, extent, seed);
  return array;
}

// An output buffer, zero-filled so that its pages are mapped before timing starts.
template <class T, std::size_t Planes>
gimbal::soa_buffer<T, Planes> make_output(std::size_t n) {
  gimbal::soa_buffer<T, Planes> out(n);
  for (std::size_t p = 0; p < Planes; ++p)
    if (n != 0) std::memset(out[p].data(), 0, n * sizeof(T));
  return out;
}

// The same buffers, kept between benchmarks: one slot per (buffer type, Slot) and size, made at the
// first use. Setting up 10^7 angles and matrices costs more than timing them, Google Benchmark calls
// a body several times (the iteration-count search, then each repetition), and with random
// interleaving the sizes alternate from one repetition to the next: rebuilding a slot at every
// change of size spent minutes of a --quick run on setup. But every family's 10^7-element data in
// float and double together is more than the machine's memory (the default report's grid was killed
// at 24 GB), so the slots share a budget (cache_budget_bytes: 70% of physical memory; at 40% the
// goals' data was made again every round and the default report ran twice as long): past it, the
// least recently used slots that the running benchmark has not used are freed, and made again when
// they are needed. Main thread only. Outputs hold whatever the last user wrote.
namespace cache {
// Registers the slot (map, n) just made, of `bytes`, with the function that frees it, then frees
// the least recently used other slots (not used by the running benchmark) until the budget holds.
void made(const void* map, std::size_t n, std::size_t bytes, std::function<void()> erase);
// Marks the slot used by the running benchmark.
void used(const void* map, std::size_t n);
// Bytes the allocator holds now (glibc's mallinfo2: heap in use and mmapped blocks).
std::size_t allocated_bytes();
// Called when a benchmark (one repetition) starts: the slots it uses are pinned until the next.
void next_benchmark();
}  // namespace cache

template <class Buffer, class Make>
Buffer& cached(std::map<std::size_t, Buffer>& slot, std::size_t n, const Make& make) {
  auto it = slot.find(n);
  if (it == slot.end()) {
    const std::size_t before = cache::allocated_bytes();
    it = slot.emplace(n, make()).first;
    const std::size_t after = cache::allocated_bytes();
    cache::made(&slot, n, after > before ? after - before : 0, [&slot, n] { slot.erase(n); });
  } else {
    cache::used(&slot, n);
  }
  return it->second;
}
template <class T>
const gimbal::vec3_buffer<T>& cached_angles(std::size_t n) {
  static std::map<std::size_t, gimbal::vec3_buffer<T>> slot;
  return cached(slot, n, [n] { return make_angles<T>(n); });
}
template <class T>
const gimbal::vec3_buffer<T>& cached_points(std::size_t n) {
  static std::map<std::size_t, gimbal::vec3_buffer<T>> slot;
  return cached(slot, n, [n] { return make_points<T>(n); });
}
template <class T>
const gimbal::soa_buffer<T, 1>& cached_array(std::size_t count) {
  static std::map<std::size_t, gimbal::soa_buffer<T, 1>> slot;
  return cached(slot, count, [count] { return make_array<T>(count); });
}
template <class T, std::size_t Planes, int Slot = 0>
gimbal::soa_buffer<T, Planes>& cached_output(std::size_t n) {
  static std::map<std::size_t, gimbal::soa_buffer<T, Planes>> slot;
  return cached(slot, n, [n] { return make_output<T, Planes>(n); });
}

// ---- threads ----------------------------------------------------------------------------------

// A TBB arena of `threads` threads, made once per count and kept.
tbb::task_arena& arena(std::size_t threads);

// body(begin, end) over [0, n) split into 16 * `threads` contiguous, nearly equal pieces
// (boundaries on multiples of 64 elements, so on cache lines for 64-byte aligned data), run by the
// arena's `threads` threads. threads <= 1: body(0, n) on the calling thread.
template <class Body>
void run_split(std::size_t threads, std::size_t n, const Body& body) {
  if (threads <= 1 || n < 64 * threads) {
    body(std::size_t{0}, n);
    return;
  }
  // 16 pieces a thread, each taken by whichever thread is free: with one piece a thread
  // (static_partitioner, as before), a worker that the hypervisor descheduled held its half of a
  // call back, and the 2-thread non-temporal copy ceiling's fastest call per repetition fell to
  // 45-56 GB/s in three runs of 30 where its median was 104-121 (66-78 with 16 pieces).
  const std::size_t lines = (n + 63) / 64;
  const std::size_t count = threads * 16;
  arena(threads).execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, count, 1),
        [&](const tbb::blocked_range<std::size_t>& pieces) {
          for (std::size_t p = pieces.begin(); p != pieces.end(); ++p) {
            const std::size_t begin = std::min(n, lines * p / count * 64);
            const std::size_t end = std::min(n, lines * (p + 1) / count * 64);
            if (begin < end) body(begin, end);
          }
        });
  });
}

// ---- memcpy and the ceilings ------------------------------------------------------------------

// Benchmark body: memcpy of `items * bytes_per_item / 2` bytes (so `bytes_per_item` of traffic
// per item, read + write), split with run_split over `threads` threads, each memcpy one contiguous
// piece (large copies let glibc use its non-temporal path, as the kernels stream). Rates as
// set_rates(state, items, bytes_per_item), so items/s compare directly with the kernel's.
void memcpy_roofline(benchmark::State& state, std::size_t items, std::size_t bytes_per_item, std::size_t threads);

// Registers memcpy_roofline as FAMILY/TYPE/memcpy/threads:T/N:N, and, when n items are at least
// ceiling_min_bytes of traffic, asks for the ceilings of the row's shape on `threads` threads
// (registered once per shape and thread count, after every family, by register_ceilings()).
// The first form takes the read:write split from a table of the known families (common.cpp) and
// treats an unknown family as a copy (1:1); the second says it.
void register_memcpy(std::string_view family, std::string_view type, std::size_t bytes_per_item,
                     std::size_t threads, std::size_t n);
void register_memcpy(std::string_view family, std::string_view type, std::size_t read_bytes_per_item,
                     std::size_t write_bytes_per_item, std::size_t threads, std::size_t n);

// Traffic per call from which a row counts as memory-bound and gets ceilings (200 MB: beyond any
// last-level cache this library is tuned for; the 10^7 rows are 240-960 MB).
inline constexpr std::size_t ceiling_min_bytes = 200'000'000;

// Registers the ceilings asked for (ceilings.cpp): named ceiling/SHAPE/STORES/threads:T/N:BYTES, with
// SHAPE "read" (one plane read), "write" (one plane written), "copy" (1:1) or rRwW (R planes read,
// W written, equal lengths), STORES "normal", "nt" (non-temporal) or "load" (read only), BYTES the
// traffic per call (about 480 MB). Always includes read, write and copy. Called by main().
void register_ceilings();

// ---- checks -----------------------------------------------------------------------------------

// Largest |out - reference| over up to `samples` matrices spread over the batch, against
// gimbal::reference::euler_to_matrix(conv, a[i], b[i], c[i]). Benchmarks call it after their
// warm-up call and skip with an error if a peer disagrees (so every row computes the same thing).
// `out` is a matrix_buffer<T> or matrix_planes<T> (anything with out[e][i]).
template <class T, class Out>
double max_error_vs_reference(const gimbal::convention& conv, const gimbal::vec3_buffer<T>& angles, const Out& out,
                              std::size_t samples = 257) {
  const std::size_t n = angles.size();
  double worst = 0;
  if (n == 0) return worst;
  for (std::size_t s = 0; s < samples; ++s) {
    const std::size_t i = s * (n - 1) / (samples > 1 ? samples - 1 : 1);
    const auto r = gimbal::reference::euler_to_matrix(conv, angles[0][i], angles[1][i], angles[2][i]);
    for (std::size_t e = 0; e < 9; ++e) {
      const double d = static_cast<double>(out[e][i]) - r[e];
      worst = std::max(worst, d < 0 ? -d : d);
    }
  }
  return worst;
}

}  // namespace gimbal_bench
