// Shared benchmark helpers (see common.hpp) and gimbal_bench's main().
#include "common.hpp"

#include <malloc.h>
#include <unistd.h>

#include <chrono>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <tuple>

#include <tbb/info.h>

#include "ceilings.hpp"
#include "peers.hpp"

#ifndef GIMBAL_BENCH_PEER_FLAGS
#define GIMBAL_BENCH_PEER_FLAGS ""
#endif
#ifndef GIMBAL_BENCH_COMPILER
#define GIMBAL_BENCH_COMPILER "unknown"
#endif
#ifndef GIMBAL_BENCH_BUILD_FLAGS
#define GIMBAL_BENCH_BUILD_FLAGS "unknown"
#endif

namespace gimbal_bench {

namespace {

std::vector<void (*)()>& registrations() {
  static std::vector<void (*)()> list;
  return list;
}

bool quick_mode = false;
std::vector<std::size_t> forced_sizes;

// ---- progress on stderr -----------------------------------------------------------------------
// Google Benchmark reports a benchmark only after its last repetition, which with random
// interleaving is near the end of the run, so the progress line is printed from the bodies: a new
// repetition starts when another benchmark's body runs, or the same body runs again with no more
// iterations than before (only the first repetition searches the iteration count, upwards).
struct progress_state {
  std::size_t total = 0;  // repetitions expected (--gimbal_progress=K), 0: unknown
  std::size_t started = 0;
  std::size_t last_id = static_cast<std::size_t>(-1);
  benchmark::IterationCount last_iterations = 0;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now(), last_print{};
  bool enabled = false;
  std::string label;  // --gimbal_progress_label: the step of a longer job this run is
};
progress_state progress;
std::size_t next_benchmark_id = 0;
const std::chrono::steady_clock::time_point program_start = std::chrono::steady_clock::now();

std::string duration_text(double seconds) {
  const long s = static_cast<long>(seconds + 0.5);
  if (s < 60) return std::to_string(s) + "s";
  if (s < 3600) return std::to_string(s / 60) + "m" + (s % 60 < 10 ? "0" : "") + std::to_string(s % 60) + "s";
  return std::to_string(s / 3600) + "h" + (s / 60 % 60 < 10 ? "0" : "") + std::to_string(s / 60 % 60) + "m";
}

void progress_step(std::size_t id, benchmark::IterationCount iterations, const std::string& name) {
  if (!progress.enabled) return;
  const bool new_repetition = id != progress.last_id || iterations <= progress.last_iterations;
  progress.last_id = id;
  progress.last_iterations = iterations;
  if (!new_repetition) return;
  ++progress.started;
  const auto now = std::chrono::steady_clock::now();
  const bool last = progress.total != 0 && progress.started >= progress.total;
  if (progress.started != 1 && !last && now - progress.last_print < std::chrono::seconds(1)) return;
  progress.last_print = now;
  const double elapsed = std::chrono::duration<double>(now - progress.start).count();
  std::string line = progress.label.empty() ? "" : progress.label + " ";
  line += "[" + std::to_string(progress.started);
  if (progress.total != 0) line += " of " + std::to_string(std::max(progress.total, progress.started));
  line += "] " + name + "  " + duration_text(elapsed);
  if (progress.total > progress.started && progress.started > 1) {
    const double left = elapsed / static_cast<double>(progress.started - 1) *
                        static_cast<double>(progress.total - progress.started + 1);
    line += ", about " + duration_text(left) + " left";
  }
  std::fprintf(stderr, "%s\n", line.c_str());
}

// ---- the buffers' shared budget (common.hpp, cached) ----------------------------------------
struct cache_entry {
  std::size_t bytes;
  std::uint64_t last_use;  // the benchmark (a count of next_benchmark calls) that used it last
  std::function<void()> erase;
};
std::map<std::pair<const void*, std::size_t>, cache_entry>& cache_entries() {
  static std::map<std::pair<const void*, std::size_t>, cache_entry> entries;
  return entries;
}
std::uint64_t cache_clock = 1;
std::size_t cache_total = 0;

std::size_t cache_budget_bytes() {
  static const std::size_t budget = [] {
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
    return pages > 0 && page > 0 ? static_cast<std::size_t>(pages) * static_cast<std::size_t>(page) / 10 * 7
                                 : std::size_t{8} << 30;
  }();
  return budget;
}

// ---- what add() collected, handed to Google Benchmark by main() ------------------------------
struct added_benchmark {
  std::string name;  // FAMILY/TYPE/IMPL/threads:T/N:N (Google Benchmark appends /real_time when T > 1)
  std::size_t threads;
  std::function<void(benchmark::State&)> body;
};
std::vector<added_benchmark>& added() {
  static std::vector<added_benchmark> list;
  return list;
}

// Registers one repetition slot of `b` (or all its repetitions, without a schedule). Each
// registration gets its own progress id, so a scheduled name that runs again counts again.
benchmark::internal::Benchmark* register_benchmark(const added_benchmark& b) {
  const std::size_t id = next_benchmark_id++;
  auto* registered = benchmark::RegisterBenchmark(b.name.c_str(), [id, &b](benchmark::State& s) {
    progress_step(id, s.max_iterations, b.name);
    cache::next_benchmark();
    b.body(s);
    // When this repetition ended, in seconds since the program started: the report divides each
    // repetition by the other row's nearest in time (tools/report/benchdata.py, time_paired_ratios),
    // so that a machine changing speed during the run does not mix its states into one ratio.
    s.counters["gimbal_t"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - program_start).count();
  });
  // One thread: the calling thread's CPU time, which other processes on a shared machine do not
  // inflate. More: wall-clock time, since the work runs on TBB workers.
  if (b.threads != 1) registered->UseRealTime();
  return registered->Unit(benchmark::kMicrosecond);
}

// A schedule file: one benchmark name a line ("/real_time" optional), optionally followed by a
// minimum time in seconds for that repetition; blank lines and lines from '#' on are ignored.
// Every line registers one repetition, in file order; Google Benchmark runs them in that order
// (without random interleaving), so tools/bench-report decides which rows run next to which.
// Returns the number of repetitions registered, or throws naming the line that is wrong.
std::size_t register_schedule(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("--gimbal_schedule: cannot read " + path);
  std::map<std::string_view, const added_benchmark*> by_name;
  for (const added_benchmark& b : added()) by_name.emplace(b.name, &b);
  std::size_t count = 0, number = 0;
  for (std::string line; std::getline(in, line);) {
    ++number;
    line = line.substr(0, line.find('#'));
    std::istringstream fields(line);
    std::string name, min_time;
    if (!(fields >> name)) continue;
    fields >> min_time;
    if (name.ends_with("/real_time")) name.resize(name.size() - std::string_view("/real_time").size());
    const auto found = by_name.find(name);
    if (found == by_name.end())
      throw std::invalid_argument(path + ":" + std::to_string(number) + ": no benchmark named " + name);
    auto* b = register_benchmark(*found->second)->Repetitions(1);
    if (!min_time.empty()) {
      char* end = nullptr;
      const double seconds = std::strtod(min_time.c_str(), &end);
      if (end == min_time.c_str() || *end != '\0' || !(seconds > 0))
        throw std::invalid_argument(path + ":" + std::to_string(number) + ": not a minimum time: " + min_time);
      b->MinTime(seconds);
    }
    ++count;
  }
  return count;
}

// The console reporter, less Google Benchmark's "Library was built as DEBUG" warning, which
// concerns Debian's build of libbenchmark (compiled without NDEBUG, so its own internal checks are
// on) and not the timings: the timed loop (`for (auto _ : state)`) is inline in benchmark.h and
// compiled here, -O2 with NDEBUG, and the library's code runs only between batches of iterations.
// The same context is printed otherwise, with one line saying so.
class console_reporter : public benchmark::ConsoleReporter {
 public:
  console_reporter() : benchmark::ConsoleReporter(OO_None) {}
  bool ReportContext(const Context& context) override {
    name_field_width_ = context.name_field_width;
    printed_header_ = false;
    prev_counters_.clear();
    std::ostringstream text;
    PrintBasicContext(&text, context);
    std::istringstream lines(text.str());
    for (std::string line; std::getline(lines, line);) {
      if (line.find("Library was built as DEBUG") != std::string::npos)
        line = "(Debian's libbenchmark is built without NDEBUG: its internal checks are on, outside the timed "
               "loops, which are compiled here with -O2 -DNDEBUG; timings are not affected)";
      GetErrorStream() << line << '\n';
    }
    return true;
  }
};

// ---- ceiling requests -------------------------------------------------------------------------
// (read planes, written planes, threads) asked for by register_memcpy(); see register_ceilings().
std::set<std::tuple<std::size_t, std::size_t, std::size_t>> ceiling_requests;

// Elements read and written per item by the known families, for register_memcpy() without a split.
struct family_shape {
  std::string_view family;
  std::size_t read, written;
};
constexpr family_shape known_shapes[] = {
    {"matrix", 3, 9},         {"points_packed", 3, 3},    {"points_soa", 3, 3},       {"points_vertices32", 8, 8},
    {"points_each", 12, 3},   {"points_euler", 6, 3},     {"points_instances", 6, 16}, {"euler_to_quat", 3, 4},
    {"quat_to_matrix", 4, 9}, {"matrix_to_quat", 9, 4},   {"matrix_to_euler", 9, 3},  {"quat_to_euler", 4, 3},
};

std::size_t element_bytes(std::string_view type) { return type == "double" ? 8 : 4; }

// The planes of a ceiling for `read`:`written` elements per item: equal counts are a copy (1:1);
// more than 13 planes are reduced by their common divisor (the ceiling loop's pool holds 13).
void request_ceiling(std::size_t read, std::size_t written, std::size_t threads) {
  if (read == written) read = written = 1;
  if (read + written > 13) {
    const std::size_t g = std::gcd(read, written);
    read /= g;
    written /= g;
  }
  if (read + written == 0 || read + written > 13) read = written = 1;
  ceiling_requests.emplace(read, written, threads);
}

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

void add(std::string_view family, std::string_view type, std::string_view impl, std::size_t threads, std::size_t n,
         std::function<void(benchmark::State&)> body) {
  added().push_back({name(family, type, impl, threads, n), threads, std::move(body)});
}

gimbal::exec exec_for(std::size_t threads, gimbal::simd_target target) {
  gimbal::exec options;
  options.threads = threads == all_cores() && threads != 1 ? 0 : threads;
  options.target = target;
  return options;
}

namespace {
// timed_loop's fastest call (counter gimbal_best_s) as items/s, when the loop timed its calls.
void set_best_rate(benchmark::State& state, std::size_t items_per_iteration) {
  const auto best = state.counters.find("gimbal_best_s");
  if (best != state.counters.end() && best->second.value > 0)
    state.counters["gimbal_best_items_per_second"] = static_cast<double>(items_per_iteration) / best->second.value;
}
}  // namespace

void set_rates(benchmark::State& state, std::size_t items_per_iteration, std::size_t bytes_per_item) {
  const auto items = static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(items_per_iteration);
  state.SetItemsProcessed(items);
  state.SetBytesProcessed(items * static_cast<std::int64_t>(bytes_per_item));
  state.counters["N"] = static_cast<double>(items_per_iteration);
  state.counters["bytes_per_item"] = static_cast<double>(bytes_per_item);
  set_best_rate(state, items_per_iteration);
}

void set_rates(benchmark::State& state, std::size_t items_per_iteration, std::size_t read_bytes_per_item,
               std::size_t write_bytes_per_item) {
  set_rates(state, items_per_iteration, read_bytes_per_item + write_bytes_per_item);
  state.counters["read_bytes_per_item"] = static_cast<double>(read_bytes_per_item);
  state.counters["write_bytes_per_item"] = static_cast<double>(write_bytes_per_item);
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
  // One pair of buffers for every size, grown to the largest asked for (memcpy's bytes need no
  // particular content, and a pair per family and size would hold gigabytes).
  static gimbal::soa_buffer<std::byte, 1> src, dst;
  if (src.size() < bytes) {
    src = gimbal::soa_buffer<std::byte, 1>();
    dst = gimbal::soa_buffer<std::byte, 1>();
    src = make_output<std::byte, 1>(bytes);
    dst = make_output<std::byte, 1>(bytes);
  }
  std::byte* const to = dst[0].data();
  const std::byte* const from = src[0].data();
  auto copy = [&] {
    run_split(threads, bytes,
              [&](std::size_t begin, std::size_t end) { std::memcpy(to + begin, from + begin, end - begin); });
  };
  copy();
  timed_loop(state, items * bytes_per_item, [&] {
    copy();
    benchmark::DoNotOptimize(to);
  });
  set_rates(state, items, bytes_per_item);
}

void register_memcpy(std::string_view family, std::string_view type, std::size_t bytes_per_item, std::size_t threads,
                     std::size_t n) {
  add(family, type, "memcpy", threads, n,
      [=](benchmark::State& state) { memcpy_roofline(state, n, bytes_per_item, threads); });
  if (n * bytes_per_item < ceiling_min_bytes) return;
  const std::size_t element = element_bytes(type);
  for (const family_shape& known : known_shapes)
    if (known.family == family && (known.read + known.written) * element == bytes_per_item) {
      request_ceiling(known.read, known.written, threads);
      return;
    }
  request_ceiling(1, 1, threads);
}

void register_memcpy(std::string_view family, std::string_view type, std::size_t read_bytes_per_item,
                     std::size_t write_bytes_per_item, std::size_t threads, std::size_t n) {
  const std::size_t bytes = read_bytes_per_item + write_bytes_per_item;
  add(family, type, "memcpy", threads, n, [=](benchmark::State& state) { memcpy_roofline(state, n, bytes, threads); });
  if (n * bytes < ceiling_min_bytes) return;
  const std::size_t element = element_bytes(type);
  request_ceiling(read_bytes_per_item / element, write_bytes_per_item / element, threads);
}

namespace {

// Traffic of one ceiling call: the size of the 10^7 float euler_to_matrix call (3 + 9 planes of
// 4 * 10^7 bytes), far beyond the caches, like the kernel rows it is compared with.
constexpr std::size_t ceiling_bytes = 480'000'000;

bool ceiling_avx512() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f");
}

std::string shape_name(std::size_t read, std::size_t written) {
  if (read == 1 && written == 0) return "read";
  if (read == 0 && written == 1) return "write";
  if (read == 1 && written == 1) return "copy";
  return "r" + std::to_string(read) + "w" + std::to_string(written);
}

void ceiling(benchmark::State& state, std::size_t read, std::size_t written, bool non_temporal, std::size_t threads) {
  const std::size_t planes = read + written;
  // Plane length: a multiple of 64 floats (run_split's piece boundaries, whole cache lines).
  const std::size_t length = ceiling_bytes / (4 * planes) / 64 * 64;
  // Every plane starts on a 4 KiB page: measured here, 3 planes read and 9 written with
  // non-temporal stores ran at 20-22 GB/s on one core with planes 64 B apart from a page
  // boundary, and at 41-44 GB/s page-aligned.
  const std::size_t stride = (length + 1023) / 1024 * 1024;
  auto& pool = cached_output<float, 1, 9>(ceiling_bytes / 4 + 1024 * 14);
  float* const base = reinterpret_cast<float*>((reinterpret_cast<std::uintptr_t>(pool[0].data()) + 4095) / 4096 * 4096);
  const float* in[13];
  float* out[13];
  for (std::size_t k = 0; k < planes; ++k) {
    float* plane = base + k * stride;
    if (k < read)
      in[k] = plane;
    else
      out[k - read] = plane;
  }
  const auto loop = ceiling_avx512() ? &ceilings::stream_avx512 : &ceilings::stream_sse2;
  float sink = 0;
  auto call = [&] {
    run_split(threads, length, [&](std::size_t begin, std::size_t end) {
      const float s = loop(in, read, out, written, begin, end, non_temporal, 1.0f);
      if (begin == 0) sink = s;
    });
  };
  call();
  const std::size_t bytes = 4 * planes * length;
  timed_loop(state, bytes, [&] {
    call();
    benchmark::DoNotOptimize(sink);
  });
  // Items are bytes: items/s = bytes/s of explicit traffic (the read-for-ownership of normal
  // stores is not counted, as in STREAM).
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(bytes));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(bytes));
  state.counters["N"] = static_cast<double>(bytes);
  state.counters["bytes_per_item"] = 1;
  state.counters["read_planes"] = static_cast<double>(read);
  state.counters["write_planes"] = static_cast<double>(written);
  set_best_rate(state, bytes);
}

}  // namespace

void register_ceilings() {
  std::set<std::tuple<std::size_t, std::size_t, std::size_t>> shapes = ceiling_requests;
  for (const auto& [read, written, threads] : ceiling_requests) {
    shapes.emplace(1, 0, threads);
    shapes.emplace(0, 1, threads);
    shapes.emplace(1, 1, threads);
  }
  for (const auto& [read, written, threads] : shapes) {
    const std::size_t planes = read + written;
    const std::size_t bytes = 4 * planes * (ceiling_bytes / (4 * planes) / 64 * 64);
    const std::string shape = shape_name(read, written);
    const std::vector<bool> stores = written == 0 ? std::vector<bool>{false} : std::vector<bool>{false, true};
    for (const bool nt : stores) {
      const char* impl = written == 0 ? "load" : (nt ? "nt" : "normal");
      add("ceiling", shape, impl, threads, bytes, [=, r = read, w = written, t = threads](benchmark::State& state) {
        ceiling(state, r, w, nt, t);
      });
    }
  }
}

namespace {

// What /proc/cpuinfo calls the CPU ("model name"), or "unknown".
std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.starts_with("model name")) {
      const std::size_t colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(" \t", colon + 1));
    }
  return "unknown";
}

// Cache sizes as the C library reads them from CPUID (sysconf): "L1d 48 KiB, L2 1024 KiB, L3 ...".
// On a virtual machine they are what the hypervisor reports.
std::string cache_sizes() {
  const std::pair<const char*, int> levels[] = {{"L1d", _SC_LEVEL1_DCACHE_SIZE},
                                                {"L2", _SC_LEVEL2_CACHE_SIZE},
                                                {"L3", _SC_LEVEL3_CACHE_SIZE}};
  std::string out;
  for (const auto& [label, key] : levels) {
    const long bytes = sysconf(key);
    if (bytes <= 0) continue;
    if (!out.empty()) out += ", ";
    out += std::string(label) + " " + std::to_string(bytes / 1024) + " KiB";
  }
  return out.empty() ? "not shown by the OS" : out;
}

std::string cpu_governor() {
  std::ifstream in("/sys/devices/system/cpu/cpu0/cpufreq/scaling_governor");
  std::string governor;
  if (in && std::getline(in, governor) && !governor.empty()) return governor;
  return "not shown by the OS";
}

}  // namespace

namespace cache {

void made(const void* map, std::size_t n, std::size_t bytes, std::function<void()> erase) {
  auto& entries = cache_entries();
  entries[{map, n}] = cache_entry{bytes, cache_clock, std::move(erase)};
  cache_total += bytes;
  while (cache_total > cache_budget_bytes()) {
    auto oldest = entries.end();
    for (auto it = entries.begin(); it != entries.end(); ++it)
      if (it->second.last_use != cache_clock && (oldest == entries.end() || it->second.last_use < oldest->second.last_use))
        oldest = it;
    if (oldest == entries.end()) break;  // everything left is the running benchmark's
    cache_total -= oldest->second.bytes;
    const auto erase_it = std::move(oldest->second.erase);
    entries.erase(oldest);
    erase_it();
  }
}

void used(const void* map, std::size_t n) {
  const auto it = cache_entries().find({map, n});
  if (it != cache_entries().end()) it->second.last_use = cache_clock;
}

std::size_t allocated_bytes() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}

void next_benchmark() { ++cache_clock; }

}  // namespace cache

}  // namespace gimbal_bench

// Flags of our own (taken out of argv before Google Benchmark sees it):
//   --gimbal_quick               fewer sizes (kept for running by hand; tools/bench-report schedules)
//   --gimbal_sizes=1000,32768    exactly these sizes
//   --gimbal_progress=K          K repetitions will run (benchmarks x repetitions, or the schedule's
//                                lines): the progress line on stderr then says "of K" and estimates
//                                the time left
//   --gimbal_progress_label=TEXT printed before each progress line (the step of tools/bench-report)
//   --gimbal_schedule=FILE       run the repetitions FILE lists, in its order (see register_schedule)
//   --gimbal_describe            print the active target and the core count, and exit
int main(int argc, char** argv) {
  std::vector<char*> args;
  std::string schedule;
  bool describe = false, interleaved = false;
  for (int i = 0; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--gimbal_quick") {
      gimbal_bench::quick_mode = true;
    } else if (arg.starts_with("--gimbal_sizes=")) {
      gimbal_bench::forced_sizes = gimbal_bench::parse_sizes(arg.substr(arg.find('=') + 1));
    } else if (arg.starts_with("--gimbal_progress=")) {
      const std::string_view value = arg.substr(arg.find('=') + 1);
      std::from_chars(value.data(), value.data() + value.size(), gimbal_bench::progress.total);
    } else if (arg.starts_with("--gimbal_progress_label=")) {
      gimbal_bench::progress.label = std::string(arg.substr(arg.find('=') + 1));
    } else if (arg.starts_with("--gimbal_schedule=")) {
      schedule = std::string(arg.substr(arg.find('=') + 1));
    } else if (arg == "--gimbal_describe") {
      describe = true;
    } else {
      interleaved = interleaved || arg == "--benchmark_enable_random_interleaving=true";
      args.push_back(argv[i]);
    }
  }
  if (describe) {
    std::printf("active_target=%s\nall_cores=%zu\n", std::string(gimbal::active_target()).c_str(),
                gimbal_bench::all_cores());
    return 0;
  }
  if (!schedule.empty() && interleaved) {
    std::fprintf(stderr, "gimbal_bench: --gimbal_schedule sets the order; --benchmark_enable_random_interleaving would shuffle it\n");
    return 2;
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
  benchmark::AddCustomContext("gimbal_cpu_model", gimbal_bench::cpu_model());
  benchmark::AddCustomContext("gimbal_caches", gimbal_bench::cache_sizes());
  benchmark::AddCustomContext("gimbal_governor", gimbal_bench::cpu_governor());
  benchmark::AddCustomContext("gimbal_compiler", GIMBAL_BENCH_COMPILER);
  benchmark::AddCustomContext("gimbal_build_flags", GIMBAL_BENCH_BUILD_FLAGS);
  benchmark::AddCustomContext("gimbal_ceiling_vector", gimbal_bench::ceiling_avx512() ? "avx512 (64 B)" : "sse2 (16 B)");
  benchmark::AddCustomContext("gimbal_ceiling_bytes", std::to_string(gimbal_bench::ceiling_bytes));
  benchmark::AddCustomContext("gimbal_ceiling_min_bytes", std::to_string(gimbal_bench::ceiling_min_bytes));

  for (auto fn : gimbal_bench::registrations()) fn();
  gimbal_bench::register_ceilings();  // after every family: they ask for their shapes
  if (schedule.empty()) {
    for (const auto& b : gimbal_bench::added()) gimbal_bench::register_benchmark(b);
  } else {
    try {
      gimbal_bench::register_schedule(schedule);
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "gimbal_bench: %s\n", e.what());
      return 2;
    }
  }
  gimbal_bench::progress.enabled = true;
  gimbal_bench::progress.start = std::chrono::steady_clock::now();
  gimbal_bench::console_reporter console;
  benchmark::RunSpecifiedBenchmarks(&console);
  benchmark::Shutdown();
  return 0;
}
