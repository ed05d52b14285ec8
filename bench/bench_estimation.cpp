// The reductions, the nearest rotation and random rotations: mean, align_vectors, nearest_rotation and
// random_rotations on every supported target, against the scalar reference, Eigen and the memcpy of
// the same bytes.
//
// Names: FAMILY/TYPE/IMPL/threads:T/N:N, IMPL a target name, "reference" (gimbal::reference),
// "eigen" or "memcpy". Inputs and traffic per item (read + written, in units of sizeof(T)):
//   mean: the quaternions of the cached yaw-pitch-roll angles quartered (a cluster about the
//     identity), weights uniform in [0, 1): 5 + 0.
//   align_vectors: b = the cached points (coordinates in [-100, 100)), a = R b plus noise of +-1,
//     weights uniform in [0, 1): 7 + 0.
//   nearest_rotation: the matrices of the cached angles with every entry moved by up to +-1e-3 (what
//     re-orthonormalising drifted rotations sees: 3 Newton steps in double, 2 in float): 9 + 4.
//   random_rotations: seed 1 from index 0: 0 + 4.
// The reductions' reference rows sum in index order on one thread (gimbal::reference::mean and
// align_vectors take the whole batch), so they are registered for one thread only; Eigen's sums are
// split like the kernels' (a weighted 4x4 / 3x3 per piece, added), then one SelfAdjointEigenSolver /
// JacobiSVD. Eigen's random rotations (Quaternion::UnitRandom, std::rand underneath) run on one
// thread only; nearest_rotation's and random_rotations' reference and Eigen rows up to 10^6 only.
// Every row's warm-up output is checked first: the reductions against the reference (1e-10 rad;
// Eigen's 1e-9, 1e-6 in float), nearest_rotation on 257 samples against
// reference::nearest_rotation, random_rotations against the reference stream (Eigen's: unit norm
// only, its stream is its own).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "common.hpp"
#include "peers_estimation.hpp"

namespace gimbal_bench {

namespace {

using gimbal::reference::quat;
using gimbal::reference::vec3;

template <class T>
struct estimation_data {
  gimbal::quat_buffer<T> q;           // mean's input
  gimbal::vec3_buffer<T> a, b;        // align_vectors' input
  gimbal::soa_buffer<T, 1> weights;   // both reductions' weights
  gimbal::matrix_buffer<T> m;         // nearest_rotation's input
  std::vector<quat> q_aos;            // the same, for gimbal::reference
  std::vector<vec3> a_aos, b_aos;
  std::vector<double> w_aos;
};

template <class T>
estimation_data<T> make_estimation_data(std::size_t n) {
  estimation_data<T> d;
  const auto& angles = cached_angles<T>(n);
  // mean's rotations: the cached angles quartered, a cluster about the identity (spread up to 0.8
  // rad) whose mean is well defined. The angles as they are would be nearly uniform over SO(3), whose
  // sum q q^T is nearly (n / 4) I: no clear largest eigenvalue, a mean that rounding moves.
  d.q = gimbal::quat_buffer<T>(n);
  {
    gimbal::vec3_buffer<T> quarter(n);
    for (std::size_t k = 0; k < 3; ++k)
      for (std::size_t i = 0; i < n; ++i) quarter[k][i] = angles[k][i] / 4;
    gimbal::euler_to_quat<T>(gimbal::yaw_pitch_roll, quarter[0], quarter[1], quarter[2], d.q.planes());
  }
  d.weights = gimbal::soa_buffer<T, 1>(n);
  fill_uniform(d.weights[0], 0, 1, 31);
  const auto& points = cached_points<T>(n);
  d.b = gimbal::vec3_buffer<T>(n);
  d.a = gimbal::vec3_buffer<T>(n);
  gimbal::vec3_buffer<T> noise = make_points<T>(n, 1.0, 41);
  const std::array<T, 9> r = {T(0.36), T(0.48), T(-0.8), T(-0.8), T(0.6), T(0), T(0.48), T(0.64), T(0.6)};  // a rotation
  for (std::size_t k = 0; k < 3; ++k) std::copy(points[k].begin(), points[k].end(), d.b[k].begin());
  gimbal::rotate_soa<T>(r, gimbal::const_planes(d.b.planes()), d.a.planes());
  for (std::size_t k = 0; k < 3; ++k)
    for (std::size_t i = 0; i < n; ++i) d.a[k][i] += noise[k][i];
  d.m = gimbal::matrix_buffer<T>(n);
  gimbal::euler_to_matrix<T>(gimbal::yaw_pitch_roll, angles[0], angles[1], angles[2], d.m.planes());
  gimbal::soa_buffer<T, 1> drift = make_array<T>(n, 1e-3, 51);
  for (std::size_t e = 0; e < 9; ++e)
    for (std::size_t i = 0; i < n; ++i) d.m[e][i] += drift[0][(i + 977 * e) % n];
  d.q_aos.resize(n), d.a_aos.resize(n), d.b_aos.resize(n), d.w_aos.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 4; ++k) d.q_aos[i][k] = d.q[k][i];
    for (int k = 0; k < 3; ++k) d.a_aos[i][k] = d.a[k][i], d.b_aos[i][k] = d.b[k][i];
    d.w_aos[i] = d.weights[0][i];
  }
  return d;
}
template <class T>
const estimation_data<T>& cached_estimation(std::size_t n) {
  static std::map<std::size_t, estimation_data<T>> slot;
  return cached(slot, n, [n] { return make_estimation_data<T>(n); });
}

// The angle between two unit quaternions' rotations.
double rotation_distance(const std::array<double, 4>& a, const std::array<double, 4>& b) {
  double dot = 0;
  for (int k = 0; k < 4; ++k) dot += a[k] * b[k];
  const double s = dot < 0 ? -1 : 1;
  double d2 = 0, p2 = 0;
  for (int k = 0; k < 4; ++k) d2 += (a[k] - s * b[k]) * (a[k] - s * b[k]), p2 += (a[k] + s * b[k]) * (a[k] + s * b[k]);
  return 2 * std::atan2(std::sqrt(d2), std::sqrt(p2));
}

// One row: call() once, check() (an error measure) against `tolerance`, then the timed loop.
template <class Call, class Check>
void run_row(benchmark::State& state, std::size_t n, std::size_t read_bytes, std::size_t written_bytes, double tolerance,
             const Call& call, const Check& check) {
  call();
  if (const double error = check(); !(error <= tolerance)) {
    char message[96];
    std::snprintf(message, sizeof message, "differs from the reference by %.3g (bound %.3g)", error, tolerance);
    state.SkipWithError(message);
    return;
  }
  timed_loop(state, n * (read_bytes + written_bytes), call);
  set_rates(state, n, read_bytes, written_bytes);
}

struct shape {
  std::string_view family;
  std::size_t read, written;  // planes of T per item
};
constexpr shape shapes[] = {{"mean", 5, 0}, {"align_vectors", 7, 0}, {"nearest_rotation", 9, 4}, {"random_rotations", 0, 4}};
constexpr const shape& shape_of(std::string_view family) {
  for (const shape& s : shapes)
    if (s.family == family) return s;
  return shapes[0];
}

// Registers one row; `make(data)` returns the (call, check) pair (the data exist only inside the
// benchmark).
template <class T, class Make>
void row(std::string_view family, std::string_view impl, std::size_t threads, std::size_t n, double tolerance,
         const Make& make) {
  const shape& sh = shape_of(family);
  add(family, type_name<T>(), impl, threads, n, [=](benchmark::State& state) {
    const auto& data = cached_estimation<T>(n);
    const auto [call, check] = make(data);
    run_row(state, n, sh.read * sizeof(T), sh.written * sizeof(T), tolerance, call, check);
  });
}

template <class T, std::size_t N>
std::array<const T*, N> pointers(const std::array<std::span<const T>, N>& planes) {
  std::array<const T*, N> p;
  for (std::size_t k = 0; k < N; ++k) p[k] = planes[k].data();
  return p;
}
template <class T, std::size_t N>
std::array<T*, N> pointers(const std::array<std::span<T>, N>& planes) {
  std::array<T*, N> p;
  for (std::size_t k = 0; k < N; ++k) p[k] = planes[k].data();
  return p;
}

template <class T>
void register_type(std::size_t threads, std::size_t n, bool peers) {
  using data_t = estimation_data<T>;
  using fn = std::function<void()>;
  using check_fn = std::function<double()>;
  using made = std::pair<fn, check_fn>;
  const bool slow_rows = !quick() || n <= 100000;
  // nearest_rotation's reference and Eigen rows run at 1-2 M/s (one SVD per matrix), random_rotations'
  // at 12-22 M/s: a 10^7 call would take seconds per repetition, and their per-element speed does not
  // change past the caches. Up to 10^6 only.
  const bool per_element_peers = slow_rows && n <= 1000000;
  // The reductions against the reference: the order of 10^7 additions moves the sums by about 1e-12
  // relative and the result with them. Eigen's sums use the quaternions as given (gimbal divides each
  // by |q|^2, 1 within 1e-7 in float).
  constexpr double exact = 1e-10, peer = sizeof(T) == 4 ? 1e-6 : 1e-9;
  constexpr double component = sizeof(T) == 4 ? 2e-6 : 1e-13;
  constexpr int uniform_bits = sizeof(T) == 4 ? 24 : 52;

  // Largest component error over 257 samples of a quaternion batch against want(i) (either sign).
  auto quat_samples = [n](const gimbal::quat_buffer<T>& out, const auto& want) {
    double worst = 0;
    for (std::size_t s = 0; s < 257 && n > 0; ++s) {
      const std::size_t i = s * (n - 1) / 256;
      const quat w = want(i);
      double same = 0, opposite = 0;
      for (int k = 0; k < 4; ++k)
        same = std::max(same, std::abs(out[k][i] - w[k])), opposite = std::max(opposite, std::abs(out[k][i] + w[k]));
      worst = std::max(worst, std::min(same, opposite));
    }
    return worst;
  };
  auto nearest_check = [=](const data_t& d, const gimbal::quat_buffer<T>& out) {
    return quat_samples(out, [&](std::size_t i) {
      gimbal::reference::matrix3 m;
      for (std::size_t e = 0; e < 9; ++e) m[e] = d.m[e][i];
      return gimbal::reference::nearest_rotation(m);
    });
  };
  auto stream_check = [=](const gimbal::quat_buffer<T>& out) {
    return quat_samples(out, [](std::size_t i) { return gimbal::reference::random_rotation(1, i, uniform_bits); });
  };

  for (gimbal::simd_target target : supported_targets()) {
    if (target == gimbal::simd_target::scalar && !slow_rows) continue;
    const gimbal::exec options = exec_for(threads, target);
    const std::string_view impl = gimbal::target_name(target);
    row<T>("mean", impl, threads, n, exact, [=](const data_t& d) {
      auto result = std::make_shared<std::array<double, 4>>();
      return made{[&d, result, options] {
                    *result = gimbal::mean<T>(std::as_const(d.q).planes(), d.weights[0], options);
                    benchmark::DoNotOptimize(result->data());
                  },
                  [&d, result] { return rotation_distance(*result, gimbal::reference::mean(d.q_aos, d.w_aos)); }};
    });
    row<T>("align_vectors", impl, threads, n, exact, [=](const data_t& d) {
      auto result = std::make_shared<gimbal::alignment>();
      return made{[&d, result, options] {
                    *result = gimbal::align_vectors<T>(std::as_const(d.a).planes(), std::as_const(d.b).planes(),
                                                       d.weights[0], options);
                    benchmark::DoNotOptimize(result.get());
                  },
                  [&d, result] {
                    return rotation_distance(result->rotation,
                                             gimbal::reference::align_vectors(d.a_aos, d.b_aos, d.w_aos).rotation);
                  }};
    });
    row<T>("nearest_rotation", impl, threads, n, component, [=](const data_t& d) {
      auto& out = cached_output<T, 4, 30>(n);
      return made{[&d, &out, options] {
                    gimbal::nearest_rotation<T>(std::as_const(d.m).planes(), out.planes(), {}, options);
                    benchmark::DoNotOptimize(out[0].data());
                  },
                  [&d, &out, nearest_check] { return nearest_check(d, out); }};
    });
    row<T>("random_rotations", impl, threads, n, component, [=](const data_t&) {
      auto& out = cached_output<T, 4, 31>(n);
      return made{[&out, options] {
                    gimbal::random_rotations<T>(1, out.planes(), 0, options);
                    benchmark::DoNotOptimize(out[0].data());
                  },
                  [&out, stream_check] { return stream_check(out); }};
    });
  }

  if (slow_rows) {
    if (threads == 1) {
      row<T>("mean", "reference", threads, n, exact, [=](const data_t& d) {
        auto result = std::make_shared<std::array<double, 4>>();
        return made{[=, &d] {
                      *result = gimbal::reference::mean(d.q_aos, d.w_aos);
                      benchmark::DoNotOptimize(result->data());
                    },
                    [&d, result] { return rotation_distance(*result, gimbal::mean<T>(std::as_const(d.q).planes(), d.weights[0])); }};
      });
      row<T>("align_vectors", "reference", threads, n, exact, [=](const data_t& d) {
        auto result = std::make_shared<gimbal::alignment>();
        return made{[=, &d] {
                      *result = gimbal::reference::align_vectors(d.a_aos, d.b_aos, d.w_aos);
                      benchmark::DoNotOptimize(result.get());
                    },
                    [&d, result] {
                      return rotation_distance(result->rotation,
                                               gimbal::align_vectors<T>(std::as_const(d.a).planes(),
                                                                        std::as_const(d.b).planes(), d.weights[0])
                                                   .rotation);
                    }};
      });
    }
    if (per_element_peers) row<T>("nearest_rotation", "reference", threads, n, component, [=](const data_t& d) {
      auto& out = cached_output<T, 4, 30>(n);
      return made{[=, &d, &out] {
                    run_split(threads, n, [&](std::size_t begin, std::size_t end) {
                      for (std::size_t i = begin; i < end; ++i) {
                        gimbal::reference::matrix3 m;
                        for (std::size_t e = 0; e < 9; ++e) m[e] = d.m[e][i];
                        const quat q = gimbal::reference::nearest_rotation(m);
                        for (int k = 0; k < 4; ++k) out[k][i] = static_cast<T>(q[k]);
                      }
                    });
                  },
                  [&d, &out, nearest_check] { return nearest_check(d, out); }};
    });
    if (per_element_peers) row<T>("random_rotations", "reference", threads, n, component, [=](const data_t&) {
      auto& out = cached_output<T, 4, 31>(n);
      return made{[=, &out] {
                    run_split(threads, n, [&](std::size_t begin, std::size_t end) {
                      for (std::size_t i = begin; i < end; ++i) {
                        const quat q = gimbal::reference::random_rotation(1, i, uniform_bits);
                        for (int k = 0; k < 4; ++k) out[k][i] = static_cast<T>(q[k]);
                      }
                    });
                  },
                  [&out, stream_check] { return stream_check(out); }};
    });
  }

  if (peers && slow_rows) {
    row<T>("mean", "eigen", threads, n, peer, [=](const data_t& d) {
      auto result = std::make_shared<std::array<double, 4>>();
      return made{[=, &d] {
                    std::array<double, 16> total{};
                    std::mutex add;
                    const auto q = pointers(std::as_const(d.q).planes());
                    run_split(threads, n, [&](std::size_t begin, std::size_t end) {
                      std::array<double, 16> part{};
                      peers::eigen_quat_moments(q.data(), d.weights[0].data(), begin, end, part.data());
                      const std::lock_guard<std::mutex> lock(add);
                      for (int e = 0; e < 16; ++e) total[e] += part[e];
                    });
                    peers::eigen_mean_from_moments(total.data(), result->data());
                    benchmark::DoNotOptimize(result->data());
                  },
                  [&d, result] { return rotation_distance(*result, gimbal::reference::mean(d.q_aos, d.w_aos)); }};
    });
    row<T>("align_vectors", "eigen", threads, n, peer, [=](const data_t& d) {
      auto result = std::make_shared<std::array<double, 4>>();
      return made{[=, &d] {
                    std::array<double, 9> total{};
                    std::mutex add;
                    const auto a = pointers(std::as_const(d.a).planes()), b = pointers(std::as_const(d.b).planes());
                    run_split(threads, n, [&](std::size_t begin, std::size_t end) {
                      std::array<double, 9> part{};
                      peers::eigen_cross_covariance(a.data(), b.data(), d.weights[0].data(), begin, end, part.data());
                      const std::lock_guard<std::mutex> lock(add);
                      for (int e = 0; e < 9; ++e) total[e] += part[e];
                    });
                    peers::eigen_kabsch(total.data(), result->data());
                    benchmark::DoNotOptimize(result->data());
                  },
                  [&d, result] {
                    return rotation_distance(*result, gimbal::reference::align_vectors(d.a_aos, d.b_aos, d.w_aos).rotation);
                  }};
    });
    if (per_element_peers) row<T>("nearest_rotation", "eigen", threads, n, sizeof(T) == 4 ? 1e-5 : 1e-12, [=](const data_t& d) {
      auto& out = cached_output<T, 4, 30>(n);
      return made{[=, &d, &out] {
                    const auto m = pointers(std::as_const(d.m).planes());
                    const auto q = pointers(out.planes());
                    run_split(threads, n, [&](std::size_t b, std::size_t e) { peers::eigen_nearest_rotation(m.data(), q.data(), b, e); });
                  },
                  [&d, &out, nearest_check] { return nearest_check(d, out); }};
    });
    if (threads == 1 && per_element_peers) {
      row<T>("random_rotations", "eigen", threads, n, 1e-5, [=](const data_t&) {
        auto& out = cached_output<T, 4, 31>(n);
        return made{[=, &out] { peers::eigen_random_quats(pointers(out.planes()).data(), 0, n); },
                    [=, &out] {
                      double worst = 0;  // unit norm: its stream is its own
                      for (std::size_t i = 0; i < n; ++i) {
                        double norm2 = 0;
                        for (int k = 0; k < 4; ++k) norm2 += static_cast<double>(out[k][i]) * out[k][i];
                        worst = std::max(worst, std::abs(std::sqrt(norm2) - 1));
                      }
                      return worst;
                    }};
      });
    }
  }

  for (const shape& sh : shapes)
    register_memcpy(sh.family, type_name<T>(), sh.read * sizeof(T), sh.written * sizeof(T), threads, n);
}

void register_estimation() {
  const bool peers = peers_supported();
  for (std::size_t n : sizes({1000, 32768, 1000000, 10000000}, {32768, 10000000}))
    for (std::size_t threads : thread_counts()) {
      register_type<float>(threads, n, peers);
      register_type<double>(threads, n, peers);
    }
}

}  // namespace

GIMBAL_BENCH_REGISTER(register_estimation);

}  // namespace gimbal_bench
