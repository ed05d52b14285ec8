// Shared benchmark helpers (see common.hpp) and gimbal_bench's main().
#include "common.hpp"

#include <charconv>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <tbb/info.h>

#include "peers.hpp"

#ifndef GIMBAL_BENCH_PEER_FLAGS
#define GIMBAL_BENCH_PEER_FLAGS ""
#endif

namespace gimbal_bench {

namespace {

std::vector<void (*)()>& registrations() {
  static std::vector<void (*)()> list;
  return list;
}

bool quick_mode = false;
std::vector<std::size_t> forced_sizes;

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

template <class T>
void fill(std::span<T> out, double lo, double hi, std::uint64_t seed) {
  std::uint64_t state = seed * 0x632be59bd9b4e019ULL;
  const double scale = (hi - lo) * 0x1p-53;
  for (T& x : out) {
    const T v = static_cast<T>(lo + static_cast<double>(splitmix64(state) >> 11) * scale);
    x = v < static_cast<T>(hi) ? v : static_cast<T>(lo);  // rounding to float may reach hi
  }
}

int cpu_isa_level() {
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
      __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512cd"))
    return 4;
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi2")) return 3;
  if (__builtin_cpu_supports("sse4.2") && __builtin_cpu_supports("popcnt")) return 2;
  return 1;
}

std::vector<std::size_t> parse_sizes(std::string_view text) {
  std::vector<std::size_t> out;
  while (!text.empty()) {
    const std::size_t comma = text.find(',');
    const std::string_view item = text.substr(0, comma);
    std::size_t value = 0;
    const auto [end, error] = std::from_chars(item.data(), item.data() + item.size(), value);
    if (error != std::errc{} || end != item.data() + item.size())
      throw std::invalid_argument("--gimbal_sizes: not a size: " + std::string(item));
    out.push_back(value);
    text = comma == std::string_view::npos ? std::string_view{} : text.substr(comma + 1);
  }
  return out;
}

}  // namespace

int add_registration(void (*fn)()) {
  registrations().push_back(fn);
  return static_cast<int>(registrations().size());
}

bool quick() { return quick_mode; }

std::vector<std::size_t> sizes(std::initializer_list<std::size_t> full,
                               std::initializer_list<std::size_t> quick_sizes) {
  if (!forced_sizes.empty()) return forced_sizes;
  return quick_mode ? std::vector<std::size_t>(quick_sizes) : std::vector<std::size_t>(full);
}

std::size_t all_cores() {
  const int n = tbb::info::default_concurrency();
  return n > 0 ? static_cast<std::size_t>(n) : 1;
}

std::vector<std::size_t> thread_counts() {
  const std::size_t all = all_cores();
  if (all == 1) return {1};
  return {1, all};
}

std::vector<gimbal::simd_target> supported_targets() {
  std::vector<gimbal::simd_target> out;
  for (gimbal::simd_target t : gimbal::compiled_targets())
    if (gimbal::target_supported(t)) out.push_back(t);
  return out;
}

bool peers_supported() { return peers::isa_level <= cpu_isa_level(); }

std::string name(std::string_view family, std::string_view type, std::string_view impl, std::size_t threads,
                 std::size_t n) {
  std::string out;
  out.append(family).append("/").append(type).append("/").append(impl);
  out.append("/threads:").append(std::to_string(threads)).append("/N:").append(std::to_string(n));
  return out;
}

benchmark::internal::Benchmark* add(std::string_view family, std::string_view type, std::string_view impl,
                                    std::size_t threads, std::size_t n, std::function<void(benchmark::State&)> body) {
  const std::string full = name(family, type, impl, threads, n);
  auto* b = benchmark::RegisterBenchmark(full.c_str(), [body = std::move(body)](benchmark::State& s) { body(s); });
  // One thread: the calling thread's CPU time, which other processes on a shared machine do not
  // inflate. More: wall-clock time, since the work runs on TBB workers.
  if (threads != 1) b->UseRealTime();
  return b->Unit(benchmark::kMicrosecond);
}

gimbal::exec exec_for(std::size_t threads, gimbal::simd_target target) {
  gimbal::exec options;
  options.threads = threads == all_cores() && threads != 1 ? 0 : threads;
  options.target = target;
  return options;
}

void set_rates(benchmark::State& state, std::size_t items_per_iteration, std::size_t bytes_per_item) {
  const auto items = static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(items_per_iteration);
  state.SetItemsProcessed(items);
  state.SetBytesProcessed(items * static_cast<std::int64_t>(bytes_per_item));
  state.counters["N"] = static_cast<double>(items_per_iteration);
  state.counters["bytes_per_item"] = static_cast<double>(bytes_per_item);
}

void fill_uniform(std::span<float> out, double lo, double hi, std::uint64_t seed) { fill(out, lo, hi, seed); }
void fill_uniform(std::span<double> out, double lo, double hi, std::uint64_t seed) { fill(out, lo, hi, seed); }

tbb::task_arena& arena(std::size_t threads) {
  static std::mutex mutex;
  static std::map<std::size_t, std::unique_ptr<tbb::task_arena>> arenas;
  const std::lock_guard<std::mutex> lock(mutex);
  auto& slot = arenas[threads];
  if (!slot) slot = std::make_unique<tbb::task_arena>(static_cast<int>(threads));
  return *slot;
}

void memcpy_roofline(benchmark::State& state, std::size_t items, std::size_t bytes_per_item, std::size_t threads) {
  if (bytes_per_item % 2 != 0) {
    state.SkipWithError("memcpy_roofline: bytes_per_item must be even (read half, write half)");
    return;
  }
  const std::size_t bytes = items * bytes_per_item / 2;
  auto& src = cached_output<std::byte, 1, 0>(bytes);
  auto& dst = cached_output<std::byte, 1, 1>(bytes);
  std::byte* const to = dst[0].data();
  const std::byte* const from = src[0].data();
  auto copy = [&] {
    run_split(threads, bytes,
              [&](std::size_t begin, std::size_t end) { std::memcpy(to + begin, from + begin, end - begin); });
  };
  copy();
  for (auto _ : state) {
    copy();
    benchmark::DoNotOptimize(to);
    benchmark::ClobberMemory();
  }
  set_rates(state, items, bytes_per_item);
}

void register_memcpy(std::string_view family, std::string_view type, std::size_t bytes_per_item, std::size_t threads,
                     std::size_t n) {
  add(family, type, "memcpy", threads, n,
      [=](benchmark::State& state) { memcpy_roofline(state, n, bytes_per_item, threads); });
}

}  // namespace gimbal_bench

// Flags of our own (taken out of argv before Google Benchmark sees it):
//   --gimbal_quick               fewer sizes (tools/bench-report --quick)
//   --gimbal_sizes=1000,32768    exactly these sizes
int main(int argc, char** argv) {
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--gimbal_quick") {
      gimbal_bench::quick_mode = true;
    } else if (arg.starts_with("--gimbal_sizes=")) {
      gimbal_bench::forced_sizes = gimbal_bench::parse_sizes(arg.substr(arg.find('=') + 1));
    } else {
      args.push_back(argv[i]);
    }
  }
  int count = static_cast<int>(args.size());
  args.push_back(nullptr);
  benchmark::Initialize(&count, args.data());
  if (benchmark::ReportUnrecognizedArguments(count, args.data())) return 1;

  std::string targets;
  for (gimbal::simd_target t : gimbal::compiled_targets()) {
    if (!targets.empty()) targets += ' ';
    targets.append(gimbal::target_name(t));
    if (!gimbal::target_supported(t)) targets += "(unsupported)";
  }
  const bool peers = gimbal_bench::peers_supported();
  if (!peers)
    std::fprintf(stderr,
                 "gimbal_bench: the peers were built with %s, which this CPU cannot run: naive/Eigen/GLM skipped "
                 "(reconfigure with -DGIMBAL_BENCH_PEER_ARCH=...)\n",
                 GIMBAL_BENCH_PEER_FLAGS);
  benchmark::AddCustomContext("gimbal_version", GIMBAL_VERSION_STRING);
  benchmark::AddCustomContext("gimbal_active_target", std::string(gimbal::active_target()));
  benchmark::AddCustomContext("gimbal_targets", targets);
  benchmark::AddCustomContext("gimbal_cpu_features", std::string(gimbal::cpu_features()));
  benchmark::AddCustomContext("gimbal_stream_threshold_bytes", std::to_string(gimbal::stream_threshold_bytes()));
  benchmark::AddCustomContext("gimbal_all_cores", std::to_string(gimbal_bench::all_cores()));
  benchmark::AddCustomContext("gimbal_bench_peer_flags", GIMBAL_BENCH_PEER_FLAGS);
  benchmark::AddCustomContext("gimbal_bench_peers", peers ? "yes" : "skipped: CPU lacks the peer ISA");
  benchmark::AddCustomContext("gimbal_bench_quick", gimbal_bench::quick_mode ? "yes" : "no");

  for (auto fn : gimbal_bench::registrations()) fn();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
