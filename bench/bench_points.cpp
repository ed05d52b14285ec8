// Point kernels (include/gimbal/points.hpp): gimbal on every supported target against the peers and
// memcpy of the same traffic (and the ceilings of its shape), all in float. Names FAMILY/float/IMPL/threads:T/N:N:
//   points_packed      rotate_packed, one R for N packed points; peers naive, eigen (Matrix3f *
//                      Matrix3Xf, split over the same TBB threads), glm (mat3 * vec3); 24 B/point
//   points_soa         rotate_soa, three planes; 24 B/point
//   points_vertices32  transform_vertices in place on 32-byte vertices (position, normal, uv):
//                      every line is read and written back, 64 B/vertex
//   points_each        rotate_each_packed, one matrix per point: 36 + 12 + 12 = 60 B/point
//   points_euler       rotate_euler (yaw_pitch_roll), angles -> points fused: 12 + 12 + 12 = 36 B/point
//   points_instances   instance_matrices, angles + translations -> 4x4 column-major: 24 + 64 = 88 B
// At N >= 10^6 each family also has IMPL-stream / IMPL-nostream rows on the best target, streaming
// stores forced on / off (the plain row uses the default, exec::use_default_streaming).
// Sizes 10^3 .. 10^7 (--gimbal_quick: 10^3, 10^5, 10^7); 10^8 with --gimbal_sizes=100000000 (1.2 GB
// of packed points in + out, about a minute per family with repetitions).
#include <array>
#include <cstddef>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "common.hpp"

// Defined in peers_points.cpp (built with the peer flags, see bench/CMakeLists.txt).
namespace gimbal_bench::peers {
void naive_rotate_packed(const float* R, const float* in, float* out, std::size_t begin, std::size_t end);
void eigen_rotate_packed(const float* R, const float* in, float* out, std::size_t begin, std::size_t end);
void glm_rotate_packed(const float* R, const float* in, float* out, std::size_t begin, std::size_t end);
}  // namespace gimbal_bench::peers

namespace gimbal_bench {

namespace {

const std::array<float, 9>& rotation() {
  static const std::array<float, 9> r = [] {
    const auto m = gimbal::reference::euler_to_matrix(gimbal::yaw_pitch_roll, 0.3, -0.7, 1.1);
    std::array<float, 9> out;
    for (int e = 0; e < 9; ++e) out[e] = static_cast<float>(m[e]);
    return out;
  }();
  return r;
}

// Largest |out - R p| / (|p| + 1) over a sample of packed points: every row must compute the same.
double packed_error(std::span<const float> in, std::span<const float> out) {
  const auto& R = rotation();
  double worst = 0;
  const std::size_t n = in.size() / 3;
  for (std::size_t s = 0; s < 257 && n; ++s) {
    const std::size_t i = s * (n - 1) / 256;
    for (int row = 0; row < 3; ++row) {
      double v = 0, scale = 1;
      for (int col = 0; col < 3; ++col) {
        v += static_cast<double>(R[3 * row + col]) * in[3 * i + col];
        scale += std::abs(static_cast<double>(in[3 * i + col]));
      }
      worst = std::max(worst, std::abs(v - out[3 * i + row]) / scale);
    }
  }
  return worst;
}

template <class Call>
void timed(benchmark::State& state, std::size_t n, std::size_t read_bytes, std::size_t write_bytes, float* probe,
           const Call& call) {
  call();  // warm-up: arenas, page faults, dispatch
  timed_loop(state, n * (read_bytes + write_bytes), [&] {
    call();
    benchmark::DoNotOptimize(probe);
  });
  set_rates(state, n, read_bytes, write_bytes);
}

// The streaming-store choice where it matters (outputs far beyond the caches, N >= 10^6): besides
// the default row (suffix ""), "-stream" forces non-temporal stores and "-nostream" forbids them.
std::vector<std::pair<std::string, gimbal::exec>> streaming_variants(std::size_t threads, std::size_t n,
                                                                     gimbal::simd_target target) {
  std::vector<std::pair<std::string, gimbal::exec>> out{{"", exec_for(threads, target)}};
  if (n >= 1000000)
    for (const bool stream : {true, false}) {
      gimbal::exec options = exec_for(threads, target);
      options.streaming_min_bytes = stream ? 0 : static_cast<std::size_t>(-1);
      out.emplace_back(stream ? "-stream" : "-nostream", options);
    }
  return out;
}

// The best target only, for the other families (the targets are compared on points_packed).
gimbal::simd_target best_target() { return supported_targets().back(); }

void register_packed(std::size_t threads, std::size_t n, bool peers, bool slow_rows) {
  constexpr std::string_view family = "points_packed";
  const auto in_of = [n] { return std::span<const float>(cached_array<float>(3 * n)[0]); };
  const auto out_of = [n] { return cached_output<float, 1, 7>(3 * n)[0]; };
  for (gimbal::simd_target target : supported_targets()) {
    if (target == gimbal::simd_target::scalar && !slow_rows) continue;
    const auto variants = target == best_target() ? streaming_variants(threads, n, target)
                                                  : streaming_variants(threads, 0, target);
    for (const auto& [suffix, options] : variants) {
      add(family, "float", std::string(gimbal::target_name(target)) + suffix, threads, n,
          [=, options = options](benchmark::State& state) {
            const auto in = in_of();
            const auto out = out_of();
            timed(state, n, 12, 12, out.data(), [&] { gimbal::rotate_packed(rotation(), in, out, options); });
            if (!(packed_error(in, out) <= 1e-6)) state.SkipWithError("wrong result");
          });
    }
  }
  if (peers) {
    using peer_fn = void (*)(const float*, const float*, float*, std::size_t, std::size_t);
    const std::pair<const char*, peer_fn> list[] = {{"naive", &peers::naive_rotate_packed},
                                                    {"eigen", &peers::eigen_rotate_packed},
                                                    {"glm", &peers::glm_rotate_packed}};
    for (const auto& [impl, fn] : list) {
      add(family, "float", impl, threads, n, [=, fn = fn](benchmark::State& state) {
        const auto in = in_of();
        const auto out = out_of();
        timed(state, n, 12, 12, out.data(), [&] {
          run_split(threads, n, [&](std::size_t begin, std::size_t end) {
            fn(rotation().data(), in.data(), out.data(), begin, end);
          });
        });
        if (!(packed_error(in, out) <= 1e-6)) state.SkipWithError("wrong result");
      });
    }
  }
  register_memcpy(family, "float", 12, 12, threads, n);
}

void register_others(std::size_t threads, std::size_t n) {
  const gimbal::simd_target target = best_target();
  for (const auto& [suffix, variant] : streaming_variants(threads, n, target)) {
    const std::string impl = std::string(gimbal::target_name(target)) + suffix;
    const gimbal::exec options = variant;

    add("points_soa", "float", impl, threads, n, [=](benchmark::State& state) {
      const auto& in = cached_points<float>(n);
      auto& out = cached_output<float, 3, 1>(n);
      timed(state, n, 12, 12, out[0].data(),
            [&] { gimbal::rotate_soa(rotation(), std::as_const(in).planes(), out.planes(), options); });
    });

    // 32-byte vertices: position at 0, normal at 12, uv at 24 (left alone), in place: every line
    // is read and written back.
    add("points_vertices32", "float", impl, threads, n, [=](benchmark::State& state) {
      auto& vertices = cached_output<float, 1, 2>(8 * n);
      const auto bytes = std::as_writable_bytes(vertices[0]);
      const gimbal::vertex_layout layout{
          .stride_bytes = 32, .position_offset = 0, .normal_offset = 12, .tangent_offset = {}};
      // A rotation and its inverse in turn would keep values bounded; one rotation is orthonormal
      // anyway (values stay at their magnitude).
      timed(state, n, 32, 32, vertices[0].data(),
            [&] { gimbal::transform_vertices(rotation(), {0.5f, 0.25f, -1.0f}, layout, bytes, options); });
    });

    add("points_each", "float", impl, threads, n, [=](benchmark::State& state) {
      const auto& angles = cached_angles<float>(n);
      auto& matrices = cached_output<float, 9, 3>(n);
      gimbal::euler_to_matrix<float>(gimbal::yaw_pitch_roll, angles[0], angles[1], angles[2], matrices.planes());
      const auto in = std::span<const float>(cached_array<float>(3 * n)[0]);
      const auto out = cached_output<float, 1, 7>(3 * n)[0];
      timed(state, n, 48, 12, out.data(),
            [&] { gimbal::rotate_each_packed(std::as_const(matrices).planes(), in, out, options); });
    });

    add("points_euler", "float", impl, threads, n, [=](benchmark::State& state) {
      const auto& angles = cached_angles<float>(n);
      const auto in = std::span<const float>(cached_array<float>(3 * n)[0]);
      const auto out = cached_output<float, 1, 7>(3 * n)[0];
      timed(state, n, 24, 12, out.data(), [&] {
        gimbal::rotate_euler<float>(gimbal::yaw_pitch_roll, angles[0], angles[1], angles[2], in, out, options);
      });
    });

    add("points_instances", "float", impl, threads, n, [=](benchmark::State& state) {
      const auto& angles = cached_angles<float>(n);
      const auto translations = std::span<const float>(cached_array<float>(3 * n)[0]);
      const auto out = cached_output<float, 1, 4>(16 * n)[0];
      timed(state, n, 24, 64, out.data(), [&] {
        gimbal::instance_matrices<float>(gimbal::yaw_pitch_roll, angles[0], angles[1], angles[2], translations, {},
                                         gimbal::instance_layout::column_major_4x4, out, options);
      });
    });
  }
  register_memcpy("points_soa", "float", 12, 12, threads, n);
  register_memcpy("points_vertices32", "float", 32, 32, threads, n);
  register_memcpy("points_each", "float", 48, 12, threads, n);
  register_memcpy("points_euler", "float", 24, 12, threads, n);
  register_memcpy("points_instances", "float", 24, 64, threads, n);
}

void register_points() {
  const bool peers = peers_supported();
  for (std::size_t n : sizes({1000, 100000, 1000000, 10000000}, {1000, 100000, 10000000}))
    for (std::size_t threads : thread_counts()) {
      const bool slow_rows = !quick() || n <= 100000;
      register_packed(threads, n, peers, slow_rows);
      register_others(threads, n);
    }
}

}  // namespace

GIMBAL_BENCH_REGISTER(register_points);

}  // namespace gimbal_bench
