// The way back and between: euler_to_quat, quat_to_matrix, matrix_to_quat, matrix_to_euler,
// quat_to_euler, convert_euler and slerp, and the frame changes map_euler (ZYX in Unity's frame to
// ZYX in ROS's), map_quats, map_matrices and convert_preset (convert_euler from the unreal preset's
// triples, degrees, to unity's) on every supported target, against the scalar reference,
// Eigen (and a naive asin/atan2 loop for matrix_to_euler) and the memcpy of the same bytes.
//
// Names: FAMILY/TYPE/IMPL/threads:T/N:N, FAMILY one of the calls above, IMPL a target name,
// "reference" (gimbal::reference per element), "eigen", "naive" or "memcpy". All rows use
// yaw-pitch-roll ("ZYX") angles with yaw, roll in [-pi, pi) and pitch in [-pi/2, pi/2); quaternions
// and matrices are those of these angles. Traffic per item (read + write), in units of sizeof(T):
//   euler_to_quat 3 + 4, quat_to_matrix 4 + 9, matrix_to_quat 9 + 4, matrix_to_euler 9 + 3,
//   quat_to_euler 4 + 3, convert_euler 3 + 3 (ZYX -> zxz), slerp 4 + 4 + 1 + 4, map_euler 3 + 3,
//   map_quats 4 + 4, map_matrices 9 + 9, convert_preset 3 + 3.
// Every row's warm-up output is checked against the reference (decompositions by the rotation
// their angles rebuild), so each row computes the same thing.
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <string>

#include "common.hpp"
#include "peers_rotations.hpp"

namespace gimbal_bench {

namespace {

using gimbal::yaw_pitch_roll;

template <class T>
struct rotation_data {
  gimbal::matrix_buffer<T> m;   // R(yaw, pitch, roll)
  gimbal::quat_buffer<T> q;     // its quaternion
  gimbal::quat_buffer<T> q1;    // another orientation, for slerp
  gimbal::soa_buffer<T, 1> t;   // slerp fractions in [0, 1)
};

// Inputs of size n, kept for the whole run like cached_angles (main thread only).
template <class T>
rotation_data<T> make_rotations(std::size_t n) {
  rotation_data<T> data;
  const auto& angles = cached_angles<T>(n);
  data.m = gimbal::matrix_buffer<T>(n);
  data.q = gimbal::quat_buffer<T>(n);
  data.q1 = gimbal::quat_buffer<T>(n);
  gimbal::euler_to_matrix<T>(yaw_pitch_roll, angles[0], angles[1], angles[2], data.m.planes());
  gimbal::euler_to_quat<T>(yaw_pitch_roll, angles[0], angles[1], angles[2], data.q.planes());
  const auto other = make_angles<T>(n, 99);
  gimbal::euler_to_quat<T>(yaw_pitch_roll, other[0], other[1], other[2], data.q1.planes());
  data.t = gimbal::soa_buffer<T, 1>(n);
  fill_uniform(data.t[0], 0, 1, 7);
  return data;
}
template <class T>
const rotation_data<T>& cached_rotations(std::size_t n) {
  static std::map<std::size_t, rotation_data<T>> slot;
  return cached(slot, n, [n] { return make_rotations<T>(n); });
}

// Largest entry error, over 257 samples, of the matrices that `rebuilt(i)` gives against the input
// matrices.
template <class T, class Rebuilt>
double max_rebuilt_error(const rotation_data<T>& data, std::size_t n, const Rebuilt& rebuilt) {
  double worst = 0;
  for (std::size_t s = 0; s < 257 && n > 0; ++s) {
    const std::size_t i = s * (n - 1) / 256;
    const gimbal::reference::matrix3 got = rebuilt(i);
    for (std::size_t e = 0; e < 9; ++e) worst = std::max(worst, std::abs(got[e] - static_cast<double>(data.m[e][i])));
  }
  return worst;
}

// The common body: one warm-up call, its check, the timed loop, the rates.
template <class Call, class Check>
void run_row(benchmark::State& state, std::size_t n, std::size_t read_bytes, std::size_t written_bytes, double tolerance,
             const Call& call, const Check& check, const void* output) {
  call();
  if (const double error = check(); !(error <= tolerance)) {
    state.SkipWithError(("differs from the reference by " + std::to_string(error)).c_str());
    return;
  }
  timed_loop(state, n * (read_bytes + written_bytes), [&] {
    call();
    benchmark::DoNotOptimize(output);
  });
  set_rates(state, n, read_bytes, written_bytes);
}

template <class T>
constexpr double tolerance = sizeof(T) == 4 ? 2e-5 : 1e-12;
// Peers' float arithmetic (and the naive loop's asin near pitch +-pi/2) is coarser: the check
// catches a wrong formula, not ulps.
template <class T>
constexpr double peer_tolerance = sizeof(T) == 4 ? 2e-3 : 1e-7;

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

// Registers one row: impl is a target name or a peer; `make` builds the (call, check, output) triple
// inside the benchmark (the data exist only then).
// The read and written planes of each family (in elements of T per item).
struct shape {
  std::string_view family;
  std::size_t read, written;
};
constexpr shape shapes[] = {{"euler_to_quat", 3, 4},  {"quat_to_matrix", 4, 9}, {"matrix_to_quat", 9, 4},
                            {"matrix_to_euler", 9, 3}, {"quat_to_euler", 4, 3},  {"convert_euler", 3, 3},
                            {"slerp", 9, 4},          {"map_euler", 3, 3},      {"map_quats", 4, 4},
                            {"map_matrices", 9, 9},   {"convert_preset", 3, 3}};
constexpr const shape& shape_of(std::string_view family) {
  for (const shape& s : shapes)
    if (s.family == family) return s;
  return shapes[0];
}

template <class T, class Make>
void row(std::string_view family, std::string_view impl, std::size_t threads, std::size_t n, bool peer,
         const Make& make) {
  const shape& sh = shape_of(family);
  add(family, type_name<T>(), impl, threads, n, [=](benchmark::State& state) {
    const auto& data = cached_rotations<T>(n);
    const auto [call, check, output] = make(data);
    run_row(state, n, sh.read * sizeof(T), sh.written * sizeof(T), peer ? peer_tolerance<T> : tolerance<T>, call, check,
            output);
  });
}

template <class T>
void register_type(std::size_t threads, std::size_t n, bool peers) {
  using data_t = rotation_data<T>;
  using fn = std::function<void()>;
  using check_fn = std::function<double()>;
  using made = std::tuple<fn, check_fn, const void*>;
  const bool slow_rows = !quick() || n <= 100000;
  const auto ypr = yaw_pitch_roll;
  const auto zxz = gimbal::convention::parse("zxz");
  const gimbal::preset& unity = gimbal::find_preset("unity");
  const gimbal::preset& ros = gimbal::find_preset("ros");
  const gimbal::preset& unreal = gimbal::find_preset("unreal");
  const gimbal::signed_permutation unity_to_ros = gimbal::frame_map(unity, ros);
  const gimbal::reference::matrix3 back = gimbal::reference::frame_matrix(ros.frame, unity.frame);
  const gimbal::reference::matrix3 to_unity = gimbal::reference::frame_matrix(unreal.frame, unity.frame);
  const gimbal::convention unity_conv = gimbal::convention::parse("zxy");  // (z, x, y): Ry(y) Rx(x) Rz(z)
  constexpr double deg = 3.14159265358979323846 / 180;

  // Angles out: rebuilt by the reference in `conv`.
  auto angle_check = [n](const data_t& data, const gimbal::convention& conv, const gimbal::vec3_buffer<T>& out) {
    return max_rebuilt_error<T>(data, n, [&](std::size_t i) {
      return gimbal::reference::euler_to_matrix(conv, out[0][i], out[1][i], out[2][i]);
    });
  };
  auto quat_check = [n](const data_t& data, const gimbal::quat_buffer<T>& out) {
    return max_rebuilt_error<T>(data, n, [&](std::size_t i) {
      return gimbal::reference::quat_to_matrix({out[0][i], out[1][i], out[2][i], out[3][i]});
    });
  };
  // Slerp against the reference, each sample's sign as the reference's (peers need not canonicalise).
  auto slerp_check = [n](const data_t& data, const gimbal::quat_buffer<T>& out) {
    double worst = 0;
    for (std::size_t s = 0; s < 257 && n > 0; ++s) {
      const std::size_t i = s * (n - 1) / 256;
      const auto want = gimbal::reference::slerp({data.q[0][i], data.q[1][i], data.q[2][i], data.q[3][i]},
                                                 {data.q1[0][i], data.q1[1][i], data.q1[2][i], data.q1[3][i]}, data.t[0][i]);
      double same = 0, opposite = 0;
      for (int k = 0; k < 4; ++k)
        same = std::max(same, std::abs(out[k][i] - want[k])), opposite = std::max(opposite, std::abs(out[k][i] + want[k]));
      worst = std::max(worst, std::min(same, opposite));
    }
    return worst;
  };
  auto matrix_check = [n](const data_t& data, const gimbal::matrix_buffer<T>& out) {
    return max_rebuilt_error<T>(data, n, [&](std::size_t i) {
      gimbal::reference::matrix3 m;
      for (std::size_t e = 0; e < 9; ++e) m[e] = out[e][i];
      return m;
    });
  };

  for (gimbal::simd_target target : supported_targets()) {
    if (target == gimbal::simd_target::scalar && !slow_rows) continue;
    const gimbal::exec options = exec_for(threads, target);
    const std::string_view impl = gimbal::target_name(target);
    row<T>("euler_to_quat", impl, threads, n, false, [=](const data_t& data) {
      const auto& angles = cached_angles<T>(n);
      auto& out = cached_output<T, 4, 10>(n);
      return made{[&, options] { gimbal::euler_to_quat<T>(ypr, angles[0], angles[1], angles[2], out.planes(), options); },
                  [&] { return quat_check(data, out); }, out[0].data()};
    });
    row<T>("quat_to_matrix", impl, threads, n, false, [=](const data_t& data) {
      auto& out = cached_output<T, 9, 11>(n);
      return made{[&, options] { gimbal::quat_to_matrix<T>(std::as_const(data.q).planes(), out.planes(), options); },
                  [&] { return matrix_check(data, out); }, out[0].data()};
    });
    row<T>("matrix_to_quat", impl, threads, n, false, [=](const data_t& data) {
      auto& out = cached_output<T, 4, 12>(n);
      return made{[&, options] { gimbal::matrix_to_quat<T>(std::as_const(data.m).planes(), out.planes(), options); },
                  [&] { return quat_check(data, out); }, out[0].data()};
    });
    row<T>("matrix_to_euler", impl, threads, n, false, [=](const data_t& data) {
      auto& out = cached_output<T, 3, 13>(n);
      return made{[&, options] {
                    gimbal::matrix_to_euler<T>(ypr, std::as_const(data.m).planes(), out[0], out[1], out[2], {}, {},
                                               options);
                  },
                  [&] { return angle_check(data, ypr, out); }, out[0].data()};
    });
    row<T>("quat_to_euler", impl, threads, n, false, [=](const data_t& data) {
      auto& out = cached_output<T, 3, 14>(n);
      return made{[&, options] {
                    gimbal::quat_to_euler<T>(ypr, std::as_const(data.q).planes(), out[0], out[1], out[2], {}, {},
                                             options);
                  },
                  [&] { return angle_check(data, ypr, out); }, out[0].data()};
    });
    row<T>("convert_euler", impl, threads, n, false, [=](const data_t& data) {
      const auto& angles = cached_angles<T>(n);
      auto& out = cached_output<T, 3, 15>(n);
      return made{[&, options] {
                    gimbal::convert_euler<T>(ypr, zxz, angles[0], angles[1], angles[2], out[0], out[1], out[2], {}, {},
                                             options);
                  },
                  [&] { return angle_check(data, zxz, out); }, out[0].data()};
    });
    // Frames: each output mapped back to Unity's frame by S^T must rebuild the input rotation.
    row<T>("map_euler", impl, threads, n, false, [=](const data_t& data) {
      const auto& angles = cached_angles<T>(n);
      auto& out = cached_output<T, 3, 17>(n);
      return made{[&, options] {
                    gimbal::map_euler<T>(ypr, unity.frame, ypr, ros.frame, angles[0], angles[1], angles[2], out[0],
                                         out[1], out[2], {}, {}, options);
                  },
                  [&] {
                    return max_rebuilt_error<T>(data, n, [&](std::size_t i) {
                      return gimbal::reference::map_matrix(back, gimbal::reference::euler_to_matrix(ypr, out[0][i], out[1][i], out[2][i]));
                    });
                  },
                  out[0].data()};
    });
    row<T>("map_quats", impl, threads, n, false, [=](const data_t& data) {
      auto& out = cached_output<T, 4, 18>(n);
      return made{[&, options] { gimbal::map_quats<T>(unity_to_ros, std::as_const(data.q).planes(), out.planes(), options); },
                  [&] {
                    return max_rebuilt_error<T>(data, n, [&](std::size_t i) {
                      return gimbal::reference::map_matrix(back, gimbal::reference::quat_to_matrix({out[0][i], out[1][i], out[2][i], out[3][i]}));
                    });
                  },
                  out[0].data()};
    });
    row<T>("map_matrices", impl, threads, n, false, [=](const data_t& data) {
      auto& out = cached_output<T, 9, 19>(n);
      return made{[&, options] { gimbal::map_matrices<T>(unity_to_ros, std::as_const(data.m).planes(), out.planes(), options); },
                  [&] {
                    return max_rebuilt_error<T>(data, n, [&](std::size_t i) {
                      gimbal::reference::matrix3 m;
                      for (std::size_t e = 0; e < 9; ++e) m[e] = out[e][i];
                      return gimbal::reference::map_matrix(back, m);
                    });
                  },
                  out[0].data()};
    });
    // The cached angles read as Unreal's (Pitch, Yaw, Roll) in degrees; checked against Unreal's
    // formula mapped to Unity's frame.
    row<T>("convert_preset", impl, threads, n, false, [=](const data_t&) {
      const auto& angles = cached_angles<T>(n);
      auto& out = cached_output<T, 3, 20>(n);
      return made{[&, options] {
                    gimbal::convert_euler<T>(unreal, unity, angles[0], angles[1], angles[2], out[0], out[1], out[2], {},
                                             {}, options);
                  },
                  [&] {
                    double worst = 0;
                    for (std::size_t k = 0; k < 257 && n > 0; ++k) {
                      const std::size_t i = k * (n - 1) / 256;
                      const gimbal::reference::matrix3 want = gimbal::reference::map_matrix(
                          to_unity, gimbal::reference::euler_to_matrix(ypr, angles[1][i] * deg, -angles[0][i] * deg, -angles[2][i] * deg));
                      const gimbal::reference::matrix3 got = gimbal::reference::euler_to_matrix(
                          unity_conv, out[2][i] * deg, out[0][i] * deg, out[1][i] * deg);
                      for (std::size_t e = 0; e < 9; ++e) worst = std::max(worst, std::abs(got[e] - want[e]));
                    }
                    return worst;
                  },
                  out[0].data()};
    });
    row<T>("slerp", impl, threads, n, false, [=](const data_t& data) {
      auto& out = cached_output<T, 4, 16>(n);
      return made{[&, options] {
                    gimbal::slerp<T>(std::as_const(data.q).planes(), std::as_const(data.q1).planes(), data.t[0],
                                     out.planes(), options);
                  },
                  [&] { return slerp_check(data, out); }, out[0].data()};
    });
  }

  if (slow_rows) {
    row<T>("matrix_to_euler", "reference", threads, n, false, [=](const data_t& data) {
      auto& out = cached_output<T, 3, 13>(n);
      return made{[&] {
                    run_split(threads, n, [&](std::size_t begin, std::size_t end) {
                      for (std::size_t i = begin; i < end; ++i) {
                        gimbal::reference::matrix3 m;
                        for (std::size_t e = 0; e < 9; ++e) m[e] = data.m[e][i];
                        const auto r = gimbal::reference::matrix_to_euler(ypr, m, 1e-7, 0);
                        out[0][i] = static_cast<T>(r.a), out[1][i] = static_cast<T>(r.b), out[2][i] = static_cast<T>(r.c);
                      }
                    });
                  },
                  [&] { return angle_check(data, ypr, out); }, out[0].data()};
    });
    row<T>("euler_to_quat", "reference", threads, n, false, [=](const data_t& data) {
      const auto& angles = cached_angles<T>(n);
      auto& out = cached_output<T, 4, 10>(n);
      return made{[&] {
                    run_split(threads, n, [&](std::size_t begin, std::size_t end) {
                      for (std::size_t i = begin; i < end; ++i) {
                        const auto q = gimbal::reference::euler_to_quat(ypr, angles[0][i], angles[1][i], angles[2][i]);
                        for (int k = 0; k < 4; ++k) out[k][i] = static_cast<T>(q[k]);
                      }
                    });
                  },
                  [&] { return quat_check(data, out); }, out[0].data()};
    });
  }

  if (peers && slow_rows) {
    row<T>("euler_to_quat", "eigen", threads, n, true, [=](const data_t& data) {
      const auto& angles = cached_angles<T>(n);
      auto& out = cached_output<T, 4, 10>(n);
      return made{[&] {
                    const auto q = pointers(out.planes());
                    run_split(threads, n, [&](std::size_t b, std::size_t e) {
                      peers::eigen_ypr_quat(angles[0].data(), angles[1].data(), angles[2].data(), q.data(), b, e);
                    });
                  },
                  [&] { return quat_check(data, out); }, out[0].data()};
    });
    using peer_fn = void (*)(const T* const[9], T*, T*, T*, std::size_t, std::size_t);
    const std::pair<const char*, peer_fn> decomposers[] = {{"eigen", &peers::eigen_matrix_ypr},
                                                           {"naive", &peers::naive_matrix_ypr}};
    for (const auto& [impl, f] : decomposers) {
      row<T>("matrix_to_euler", impl, threads, n, true, [=](const data_t& data) {
        auto& out = cached_output<T, 3, 13>(n);
        return made{[&, f] {
                      const auto m = pointers(std::as_const(data.m).planes());
                      run_split(threads, n, [&](std::size_t b, std::size_t e) {
                        f(m.data(), out[0].data(), out[1].data(), out[2].data(), b, e);
                      });
                    },
                    [&] { return angle_check(data, ypr, out); }, out[0].data()};
      });
    }
    row<T>("matrix_to_quat", "eigen", threads, n, true, [=](const data_t& data) {
      auto& out = cached_output<T, 4, 12>(n);
      return made{[&] {
                    const auto m = pointers(std::as_const(data.m).planes());
                    const auto q = pointers(out.planes());
                    run_split(threads, n, [&](std::size_t b, std::size_t e) { peers::eigen_matrix_quat(m.data(), q.data(), b, e); });
                  },
                  [&] { return quat_check(data, out); }, out[0].data()};
    });
    row<T>("quat_to_matrix", "eigen", threads, n, true, [=](const data_t& data) {
      auto& out = cached_output<T, 9, 11>(n);
      return made{[&] {
                    const auto q = pointers(std::as_const(data.q).planes());
                    const auto m = pointers(out.planes());
                    run_split(threads, n, [&](std::size_t b, std::size_t e) { peers::eigen_quat_matrix(q.data(), m.data(), b, e); });
                  },
                  [&] { return matrix_check(data, out); }, out[0].data()};
    });
    row<T>("slerp", "eigen", threads, n, true, [=](const data_t& data) {
      auto& out = cached_output<T, 4, 16>(n);
      return made{[&] {
                    const auto q0 = pointers(std::as_const(data.q).planes()), q1 = pointers(std::as_const(data.q1).planes());
                    const auto o = pointers(out.planes());
                    run_split(threads, n, [&](std::size_t b, std::size_t e) {
                      peers::eigen_slerp(q0.data(), q1.data(), data.t[0].data(), o.data(), b, e);
                    });
                  },
                  [&] { return slerp_check(data, out); }, out[0].data()};
    });
  }

  for (const shape& sh : shapes)
    register_memcpy(sh.family, type_name<T>(), sh.read * sizeof(T), sh.written * sizeof(T), threads, n);
}

void register_rotations() {
  const bool peers = peers_supported();
  for (std::size_t n : sizes({1000, 32768, 1000000, 10000000}, {32768, 10000000}))
    for (std::size_t threads : thread_counts()) {
      register_type<float>(threads, n, peers);
      register_type<double>(threads, n, peers);
    }
}

}  // namespace

GIMBAL_BENCH_REGISTER(register_rotations);

}  // namespace gimbal_bench
