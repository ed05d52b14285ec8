// The rotation algebra (include/gimbal/algebra.hpp) on every supported target against the scalar
// reference, Eigen (where it has the operation), a naive loop and the memcpy of the same bytes (and
// the memory ceilings of each shape), in float and double. Names FAMILY/TYPE/IMPL/threads:T/N:N,
// FAMILY the call:
//   quat_multiply        a * b, elementwise (Eigen: the Quaternion product loop)       8 read : 4 written
//   rotvec_to_quat       rotation vectors -> quaternions (Eigen: Quaternion(AngleAxis(|v|, v / |v|)))  3 : 4
//   quat_to_rotvec       (Eigen: AngleAxis(q), angle * axis)                            4 : 3
//   mrp_to_quat          MRPs -> quaternions (no Eigen)                                 3 : 4
//   quat_to_mrp                                                                         4 : 3
//   quat_inverse         (Eigen: Quaternion::inverse())                                 4 : 4
//   matrix_multiply      A B of 3x3 matrices in 9 planes each (Eigen: Matrix3 product) 18 : 9
//   rotate_each_by_quat  point i (packed xyz) by quaternion i (Eigen: q * v)            7 : 3
//   rotation_angle       (Eigen: AngleAxis(q).angle())                                  4 : 1
//   angle_between        (Eigen: a.angularDistance(b))                                  8 : 1
// (elements of T per item). Inputs: unit quaternions of yaw-pitch-roll angles (yaw, roll in
// [-pi, pi), pitch in [-pi/2, pi/2)), their rotation vectors, MRPs and matrices, points in
// [-100, 100)^3. Every row's warm-up output is checked against gimbal::reference on 257 samples
// before it is timed (a row that differs is reported as an error, not a speed).
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "common.hpp"
#include "peers_algebra.hpp"

namespace gimbal_bench {

namespace {

template <class T>
struct algebra_data {
  gimbal::quat_buffer<T> a, b;        // quaternions of two sets of angles
  gimbal::vec3_buffer<T> rotvec, mrp;  // a's rotation vectors and MRPs
  gimbal::matrix_buffer<T> ma, mb;     // a's and b's matrices
};

template <class T>
algebra_data<T> make_algebra_data(std::size_t n) {
  algebra_data<T> d{gimbal::quat_buffer<T>(n),  gimbal::quat_buffer<T>(n),  gimbal::vec3_buffer<T>(n),
                    gimbal::vec3_buffer<T>(n),  gimbal::matrix_buffer<T>(n), gimbal::matrix_buffer<T>(n)};
  const auto& angles = cached_angles<T>(n);
  const auto other = make_angles<T>(n, 99);
  gimbal::euler_to_quat<T>(gimbal::yaw_pitch_roll, angles[0], angles[1], angles[2], d.a.planes());
  gimbal::euler_to_quat<T>(gimbal::yaw_pitch_roll, other[0], other[1], other[2], d.b.planes());
  gimbal::quat_to_rotvec<T>(std::as_const(d.a).planes(), d.rotvec.planes());
  gimbal::quat_to_mrp<T>(std::as_const(d.a).planes(), d.mrp.planes());
  gimbal::quat_to_matrix<T>(std::as_const(d.a).planes(), d.ma.planes());
  gimbal::quat_to_matrix<T>(std::as_const(d.b).planes(), d.mb.planes());
  return d;
}
template <class T>
const algebra_data<T>& cached_algebra(std::size_t n) {
  static std::map<std::size_t, algebra_data<T>> slot;
  return cached(slot, n, [n] { return make_algebra_data<T>(n); });
}

// Packed points, 3n values.
template <class T>
std::span<const T> points_of(std::size_t n) {
  return cached_array<T>(3 * n)[0];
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
gimbal::reference::quat quat_at(const gimbal::quat_buffer<T>& q, std::size_t i) {
  return {q[0][i], q[1][i], q[2][i], q[3][i]};
}

// Largest error over 257 samples of `got(i)` (N components) against `want(i)`; Quaternion outputs
// compare either sign (peers need not canonicalise).
template <std::size_t N, class Got, class Want>
double sampled_error(std::size_t n, bool either_sign, const Got& got, const Want& want) {
  double worst = 0;
  for (std::size_t s = 0; s < 257 && n > 0; ++s) {
    const std::size_t i = s * (n - 1) / 256;
    const std::array<double, N> g = got(i), w = want(i);
    double same = 0, opposite = 0;
    for (std::size_t k = 0; k < N; ++k)
      same = std::max(same, std::abs(g[k] - w[k])), opposite = std::max(opposite, std::abs(g[k] + w[k]));
    const double e = either_sign ? std::min(same, opposite) : same;
    worst = std::max(worst, std::isnan(e) ? INFINITY : e);
  }
  return worst;
}

// One row: `make(data)` gives (call, check, output) inside the benchmark (the data exist only then).
template <class T>
constexpr double tolerance = sizeof(T) == 4 ? 2e-5 : 1e-12;
// The peers' arithmetic (acos near 1, no renormalisation) is coarser: the check catches a wrong
// formula, not ulps.
template <class T>
constexpr double peer_tolerance = sizeof(T) == 4 ? 2e-3 : 1e-6;

struct shape {
  std::string_view family;
  std::size_t read, written;  // elements of T per item
};
constexpr shape shapes[] = {{"quat_multiply", 8, 4},     {"rotvec_to_quat", 3, 4},     {"quat_to_rotvec", 4, 3},
                            {"mrp_to_quat", 3, 4},       {"quat_to_mrp", 4, 3},        {"quat_inverse", 4, 4},
                            {"matrix_multiply", 18, 9},  {"rotate_each_by_quat", 7, 3}, {"rotation_angle", 4, 1},
                            {"angle_between", 8, 1}};
constexpr const shape& shape_of(std::string_view family) {
  for (const shape& s : shapes)
    if (s.family == family) return s;
  return shapes[0];
}

using made = std::tuple<std::function<void()>, std::function<double()>, const void*>;

template <class T, class Make>
void row(std::string_view family, std::string_view impl, std::size_t threads, std::size_t n, bool peer, const Make& make) {
  const shape& sh = shape_of(family);
  add(family, type_name<T>(), impl, threads, n, [=](benchmark::State& state) {
    const auto& data = cached_algebra<T>(n);
    const auto [call, check, output] = make(data);
    call();  // warm-up: arenas, page faults, dispatch
    if (const double error = check(); !(error <= (peer ? peer_tolerance<T> : tolerance<T>))) {
      state.SkipWithError(("differs from the reference by " + std::to_string(error)).c_str());
      return;
    }
    timed_loop(state, n * (sh.read + sh.written) * sizeof(T), [&] {
      call();
      benchmark::DoNotOptimize(output);
    });
    set_rates(state, n, sh.read * sizeof(T), sh.written * sizeof(T));
  });
}

// The checks: each family's outputs against the reference.
template <class T>
struct checks {
  using data_t = algebra_data<T>;
  using ref = gimbal::reference::quat;
  std::size_t n;

  double product(const data_t& d, const gimbal::quat_buffer<T>& out) const {
    return sampled_error<4>(n, true, [&](std::size_t i) { return quat_at(out, i); },
                            [&](std::size_t i) { return gimbal::reference::quat_multiply(quat_at(d.a, i), quat_at(d.b, i)); });
  }
  double from_rotvec(const data_t& d, const gimbal::quat_buffer<T>& out) const {
    return sampled_error<4>(n, true, [&](std::size_t i) { return quat_at(out, i); }, [&](std::size_t i) {
      return gimbal::reference::rotvec_to_quat({d.rotvec[0][i], d.rotvec[1][i], d.rotvec[2][i]});
    });
  }
  double to_rotvec(const data_t& d, const gimbal::vec3_buffer<T>& out) const {
    return sampled_error<3>(n, false, [&](std::size_t i) { return std::array<double, 3>{out[0][i], out[1][i], out[2][i]}; },
                            [&](std::size_t i) { return gimbal::reference::quat_to_rotvec(quat_at(d.a, i)); });
  }
  double from_mrp(const data_t& d, const gimbal::quat_buffer<T>& out) const {
    return sampled_error<4>(n, true, [&](std::size_t i) { return quat_at(out, i); }, [&](std::size_t i) {
      return gimbal::reference::mrp_to_quat({d.mrp[0][i], d.mrp[1][i], d.mrp[2][i]});
    });
  }
  double to_mrp(const data_t& d, const gimbal::vec3_buffer<T>& out) const {
    return sampled_error<3>(n, false, [&](std::size_t i) { return std::array<double, 3>{out[0][i], out[1][i], out[2][i]}; },
                            [&](std::size_t i) { return gimbal::reference::quat_to_mrp(quat_at(d.a, i)); });
  }
  double inverse(const data_t& d, const gimbal::quat_buffer<T>& out) const {
    return sampled_error<4>(n, true, [&](std::size_t i) { return quat_at(out, i); },
                            [&](std::size_t i) { return gimbal::reference::quat_inverse(quat_at(d.a, i)); });
  }
  double matrices(const data_t& d, const gimbal::matrix_buffer<T>& out) const {
    return sampled_error<9>(n, false, [&](std::size_t i) {
      std::array<double, 9> m;
      for (std::size_t e = 0; e < 9; ++e) m[e] = out[e][i];
      return m;
    }, [&](std::size_t i) {
      gimbal::reference::matrix3 a, b;
      for (std::size_t e = 0; e < 9; ++e) a[e] = d.ma[e][i], b[e] = d.mb[e][i];
      return gimbal::reference::matrix_multiply(a, b);
    });
  }
  // Points in [-100, 100): relative to 100.
  double rotated(const data_t& d, std::span<const T> out) const {
    const std::span<const T> p = points_of<T>(n);
    return sampled_error<3>(n, false, [&](std::size_t i) {
      return std::array<double, 3>{out[3 * i] / 100.0, out[3 * i + 1] / 100.0, out[3 * i + 2] / 100.0};
    }, [&](std::size_t i) {
      const auto r = gimbal::reference::rotate_by_quat(quat_at(d.a, i), {p[3 * i], p[3 * i + 1], p[3 * i + 2]});
      return std::array<double, 3>{r[0] / 100, r[1] / 100, r[2] / 100};
    });
  }
  double angle(const data_t& d, std::span<const T> out) const {
    return sampled_error<1>(n, false, [&](std::size_t i) { return std::array<double, 1>{out[i]}; },
                            [&](std::size_t i) { return std::array<double, 1>{gimbal::reference::rotation_angle(quat_at(d.a, i))}; });
  }
  double between(const data_t& d, std::span<const T> out) const {
    return sampled_error<1>(n, false, [&](std::size_t i) { return std::array<double, 1>{out[i]}; }, [&](std::size_t i) {
      return std::array<double, 1>{gimbal::reference::angle_between(quat_at(d.a, i), quat_at(d.b, i))};
    });
  }
};

// Output slots (cached_output's Slot), one per family so that rows of different families do not
// share (and rewrite) each other's outputs.
enum slot : int { s_quat = 40, s_rotvec, s_mrp_quat, s_mrp, s_inverse, s_matrix, s_points, s_angle, s_between };

template <class T>
void register_type(std::size_t threads, std::size_t n, bool peers) {
  using data_t = algebra_data<T>;
  const checks<T> check{n};
  const bool slow_rows = !quick() || n <= 100000;

  // gimbal on every target, then the scalar reference per element (run_split like the peers).
  for (gimbal::simd_target target : supported_targets()) {
    if (target == gimbal::simd_target::scalar && !slow_rows) continue;
    const gimbal::exec x = exec_for(threads, target);
    const std::string_view impl = gimbal::target_name(target);
    // The streaming choice of the memory-bound calls at the large sizes, on the best target:
    // "-stream" forces non-temporal stores, "-nostream" forbids them (the plain row is the
    // default: streamed from 64 MiB).
    std::vector<std::pair<std::string, gimbal::exec>> variants{{std::string(impl), x}};
    if (n >= 1000000 && target == supported_targets().back())
      for (const bool stream : {true, false}) {
        gimbal::exec v = x;
        v.streaming_min_bytes = stream ? 0 : static_cast<std::size_t>(-1);
        variants.emplace_back(std::string(impl) + (stream ? "-stream" : "-nostream"), v);
      }
    for (const auto& [name, variant] : variants) {
      const gimbal::exec o = variant;
      row<T>("quat_multiply", name, threads, n, false, [=](const data_t& d) {
        auto& out = cached_output<T, 4, s_quat>(n);
        return made{[&, o] { gimbal::quat_multiply<T>(std::as_const(d.a).planes(), std::as_const(d.b).planes(), out.planes(), {}, o); },
                    [&, check] { return check.product(d, out); }, out[0].data()};
      });
      row<T>("mrp_to_quat", name, threads, n, false, [=](const data_t& d) {
        auto& out = cached_output<T, 4, s_mrp_quat>(n);
        return made{[&, o] { gimbal::mrp_to_quat<T>(std::as_const(d.mrp).planes(), out.planes(), o); },
                    [&, check] { return check.from_mrp(d, out); }, out[0].data()};
      });
      row<T>("quat_to_mrp", name, threads, n, false, [=](const data_t& d) {
        auto& out = cached_output<T, 3, s_mrp>(n);
        return made{[&, o] { gimbal::quat_to_mrp<T>(std::as_const(d.a).planes(), out.planes(), o); },
                    [&, check] { return check.to_mrp(d, out); }, out[0].data()};
      });
      row<T>("quat_inverse", name, threads, n, false, [=](const data_t& d) {
        auto& out = cached_output<T, 4, s_inverse>(n);
        return made{[&, o] { gimbal::quat_inverse<T>(std::as_const(d.a).planes(), out.planes(), {}, o); },
                    [&, check] { return check.inverse(d, out); }, out[0].data()};
      });
      row<T>("matrix_multiply", name, threads, n, false, [=](const data_t& d) {
        auto& out = cached_output<T, 9, s_matrix>(n);
        return made{[&, o] { gimbal::matrix_multiply<T>(std::as_const(d.ma).planes(), std::as_const(d.mb).planes(), out.planes(), o); },
                    [&, check] { return check.matrices(d, out); }, out[0].data()};
      });
      row<T>("rotate_each_by_quat", name, threads, n, false, [=](const data_t& d) {
        const std::span<T> out = cached_output<T, 1, s_points>(3 * n)[0];
        return made{[=, &d] { gimbal::rotate_each_by_quat<T>(std::as_const(d.a).planes(), points_of<T>(n), out, o); },
                    [=, &d] { return check.rotated(d, out); }, out.data()};
      });
    }
    row<T>("rotvec_to_quat", impl, threads, n, false, [=](const data_t& d) {
      auto& out = cached_output<T, 4, s_quat>(n);
      return made{[&, x] { gimbal::rotvec_to_quat<T>(std::as_const(d.rotvec).planes(), out.planes(), x); },
                  [&, check] { return check.from_rotvec(d, out); }, out[0].data()};
    });
    row<T>("quat_to_rotvec", impl, threads, n, false, [=](const data_t& d) {
      auto& out = cached_output<T, 3, s_rotvec>(n);
      return made{[&, x] { gimbal::quat_to_rotvec<T>(std::as_const(d.a).planes(), out.planes(), x); },
                  [&, check] { return check.to_rotvec(d, out); }, out[0].data()};
    });
    row<T>("rotation_angle", impl, threads, n, false, [=](const data_t& d) {
      const std::span<T> out = cached_output<T, 1, s_angle>(n)[0];
      return made{[=, &d] { gimbal::rotation_angle<T>(std::as_const(d.a).planes(), out, x); },
                  [=, &d] { return check.angle(d, out); }, out.data()};
    });
    row<T>("angle_between", impl, threads, n, false, [=](const data_t& d) {
      const std::span<T> out = cached_output<T, 1, s_between>(n)[0];
      return made{[=, &d] { gimbal::angle_between<T>(std::as_const(d.a).planes(), std::as_const(d.b).planes(), out, x); },
                  [=, &d] { return check.between(d, out); }, out.data()};
    });
  }

  if (slow_rows) {
    // The scalar reference, per element, rounded to T.
    auto each = [threads, n](const auto& body) { run_split(threads, n, body); };
    row<T>("quat_multiply", "reference", threads, n, false, [=](const data_t& d) {
      auto& out = cached_output<T, 4, s_quat>(n);
      return made{[&, each] {
                    each([&](std::size_t b, std::size_t e) {
                      for (std::size_t i = b; i < e; ++i) {
                        const auto q = gimbal::reference::quat_multiply(quat_at(d.a, i), quat_at(d.b, i));
                        for (int k = 0; k < 4; ++k) out[k][i] = static_cast<T>(q[k]);
                      }
                    });
                  },
                  [&, check] { return check.product(d, out); }, out[0].data()};
    });
    row<T>("rotvec_to_quat", "reference", threads, n, false, [=](const data_t& d) {
      auto& out = cached_output<T, 4, s_quat>(n);
      return made{[&, each] {
                    each([&](std::size_t b, std::size_t e) {
                      for (std::size_t i = b; i < e; ++i) {
                        const auto q = gimbal::reference::rotvec_to_quat({d.rotvec[0][i], d.rotvec[1][i], d.rotvec[2][i]});
                        for (int k = 0; k < 4; ++k) out[k][i] = static_cast<T>(q[k]);
                      }
                    });
                  },
                  [&, check] { return check.from_rotvec(d, out); }, out[0].data()};
    });
    row<T>("quat_to_rotvec", "reference", threads, n, false, [=](const data_t& d) {
      auto& out = cached_output<T, 3, s_rotvec>(n);
      return made{[&, each] {
                    each([&](std::size_t b, std::size_t e) {
                      for (std::size_t i = b; i < e; ++i) {
                        const auto v = gimbal::reference::quat_to_rotvec(quat_at(d.a, i));
                        for (int k = 0; k < 3; ++k) out[k][i] = static_cast<T>(v[k]);
                      }
                    });
                  },
                  [&, check] { return check.to_rotvec(d, out); }, out[0].data()};
    });
    row<T>("rotate_each_by_quat", "reference", threads, n, false, [=](const data_t& d) {
      const std::span<T> out = cached_output<T, 1, s_points>(3 * n)[0];
      return made{[=, &d] {
                    const std::span<const T> p = points_of<T>(n);
                    each([&](std::size_t b, std::size_t e) {
                      for (std::size_t i = b; i < e; ++i) {
                        const auto r = gimbal::reference::rotate_by_quat(quat_at(d.a, i), {p[3 * i], p[3 * i + 1], p[3 * i + 2]});
                        for (int k = 0; k < 3; ++k) out[3 * i + k] = static_cast<T>(r[k]);
                      }
                    });
                  },
                  [=, &d] { return check.rotated(d, out); }, out.data()};
    });
    row<T>("angle_between", "reference", threads, n, false, [=](const data_t& d) {
      const std::span<T> out = cached_output<T, 1, s_between>(n)[0];
      return made{[=, &d] {
                    each([&](std::size_t b, std::size_t e) {
                      for (std::size_t i = b; i < e; ++i)
                        out[i] = static_cast<T>(gimbal::reference::angle_between(quat_at(d.a, i), quat_at(d.b, i)));
                    });
                  },
                  [=, &d] { return check.between(d, out); }, out.data()};
    });
  }

  if (peers && slow_rows) {
    using quat_pair_fn = void (*)(const T* const*, const T* const*, T* const*, std::size_t, std::size_t);
    for (const auto& [impl, f] : {std::pair<const char*, quat_pair_fn>{"eigen", &peers::eigen_quat_multiply},
                                  std::pair<const char*, quat_pair_fn>{"naive", &peers::naive_quat_multiply}})
      row<T>("quat_multiply", impl, threads, n, true, [=, f = f](const data_t& d) {
        auto& out = cached_output<T, 4, s_quat>(n);
        return made{[&, f] {
                      const auto a = pointers(std::as_const(d.a).planes()), b = pointers(std::as_const(d.b).planes());
                      const auto o = pointers(out.planes());
                      run_split(threads, n, [&](std::size_t s, std::size_t e) { f(a.data(), b.data(), o.data(), s, e); });
                    },
                    [&, check] { return check.product(d, out); }, out[0].data()};
      });
    using to_quat_fn = void (*)(const T* const*, T* const*, std::size_t, std::size_t);
    for (const auto& [impl, f] : {std::pair<const char*, to_quat_fn>{"eigen", &peers::eigen_rotvec_quat},
                                  std::pair<const char*, to_quat_fn>{"naive", &peers::naive_rotvec_quat}})
      row<T>("rotvec_to_quat", impl, threads, n, true, [=, f = f](const data_t& d) {
        auto& out = cached_output<T, 4, s_quat>(n);
        return made{[&, f] {
                      const auto v = pointers(std::as_const(d.rotvec).planes());
                      const auto o = pointers(out.planes());
                      run_split(threads, n, [&](std::size_t s, std::size_t e) { f(v.data(), o.data(), s, e); });
                    },
                    [&, check] { return check.from_rotvec(d, out); }, out[0].data()};
      });
    row<T>("mrp_to_quat", "naive", threads, n, true, [=](const data_t& d) {
      auto& out = cached_output<T, 4, s_mrp_quat>(n);
      return made{[&] {
                    const auto v = pointers(std::as_const(d.mrp).planes());
                    const auto o = pointers(out.planes());
                    run_split(threads, n, [&](std::size_t s, std::size_t e) { peers::naive_mrp_quat(v.data(), o.data(), s, e); });
                  },
                  [&, check] { return check.from_mrp(d, out); }, out[0].data()};
    });
    using from_quat_fn = void (*)(const T* const*, T* const*, std::size_t, std::size_t);
    for (const auto& [impl, f] : {std::pair<const char*, from_quat_fn>{"eigen", &peers::eigen_quat_rotvec},
                                  std::pair<const char*, from_quat_fn>{"naive", &peers::naive_quat_rotvec}})
      row<T>("quat_to_rotvec", impl, threads, n, true, [=, f = f](const data_t& d) {
        auto& out = cached_output<T, 3, s_rotvec>(n);
        return made{[&, f] {
                      const auto q = pointers(std::as_const(d.a).planes());
                      const auto o = pointers(out.planes());
                      run_split(threads, n, [&](std::size_t s, std::size_t e) { f(q.data(), o.data(), s, e); });
                    },
                    [&, check] { return check.to_rotvec(d, out); }, out[0].data()};
      });
    row<T>("quat_to_mrp", "naive", threads, n, true, [=](const data_t& d) {
      auto& out = cached_output<T, 3, s_mrp>(n);
      return made{[&] {
                    const auto q = pointers(std::as_const(d.a).planes());
                    const auto o = pointers(out.planes());
                    run_split(threads, n, [&](std::size_t s, std::size_t e) { peers::naive_quat_mrp(q.data(), o.data(), s, e); });
                  },
                  [&, check] { return check.to_mrp(d, out); }, out[0].data()};
    });
    for (const auto& [impl, f] : {std::pair<const char*, from_quat_fn>{"eigen", &peers::eigen_quat_inverse},
                                  std::pair<const char*, from_quat_fn>{"naive", &peers::naive_quat_inverse}})
      row<T>("quat_inverse", impl, threads, n, true, [=, f = f](const data_t& d) {
        auto& out = cached_output<T, 4, s_inverse>(n);
        return made{[&, f] {
                      const auto q = pointers(std::as_const(d.a).planes());
                      const auto o = pointers(out.planes());
                      run_split(threads, n, [&](std::size_t s, std::size_t e) { f(q.data(), o.data(), s, e); });
                    },
                    [&, check] { return check.inverse(d, out); }, out[0].data()};
      });
    for (const auto& [impl, f] : {std::pair<const char*, quat_pair_fn>{"eigen", &peers::eigen_matrix_multiply},
                                  std::pair<const char*, quat_pair_fn>{"naive", &peers::naive_matrix_multiply}})
      row<T>("matrix_multiply", impl, threads, n, true, [=, f = f](const data_t& d) {
        auto& out = cached_output<T, 9, s_matrix>(n);
        return made{[&, f] {
                      const auto a = pointers(std::as_const(d.ma).planes()), b = pointers(std::as_const(d.mb).planes());
                      const auto o = pointers(out.planes());
                      run_split(threads, n, [&](std::size_t s, std::size_t e) { f(a.data(), b.data(), o.data(), s, e); });
                    },
                    [&, check] { return check.matrices(d, out); }, out[0].data()};
      });
    using rotate_fn = void (*)(const T* const*, const T*, T*, std::size_t, std::size_t);
    for (const auto& [impl, f] : {std::pair<const char*, rotate_fn>{"eigen", &peers::eigen_rotate_by_quat},
                                  std::pair<const char*, rotate_fn>{"naive", &peers::naive_rotate_by_quat}})
      row<T>("rotate_each_by_quat", impl, threads, n, true, [=, f = f](const data_t& d) {
        const std::span<T> out = cached_output<T, 1, s_points>(3 * n)[0];
        return made{[=, &d] {
                      const auto q = pointers(std::as_const(d.a).planes());
                      const std::span<const T> p = points_of<T>(n);
                      run_split(threads, n, [&](std::size_t s, std::size_t e) { f(q.data(), p.data(), out.data(), s, e); });
                    },
                    [=, &d] { return check.rotated(d, out); }, out.data()};
      });
    using angle_fn = void (*)(const T* const*, T*, std::size_t, std::size_t);
    for (const auto& [impl, f] : {std::pair<const char*, angle_fn>{"eigen", &peers::eigen_rotation_angle},
                                  std::pair<const char*, angle_fn>{"naive", &peers::naive_rotation_angle}})
      row<T>("rotation_angle", impl, threads, n, true, [=, f = f](const data_t& d) {
        const std::span<T> out = cached_output<T, 1, s_angle>(n)[0];
        return made{[=, &d] {
                      const auto q = pointers(std::as_const(d.a).planes());
                      run_split(threads, n, [&](std::size_t s, std::size_t e) { f(q.data(), out.data(), s, e); });
                    },
                    [=, &d] { return check.angle(d, out); }, out.data()};
      });
    using between_fn = void (*)(const T* const*, const T* const*, T*, std::size_t, std::size_t);
    for (const auto& [impl, f] : {std::pair<const char*, between_fn>{"eigen", &peers::eigen_angle_between},
                                  std::pair<const char*, between_fn>{"naive", &peers::naive_angle_between}})
      row<T>("angle_between", impl, threads, n, true, [=, f = f](const data_t& d) {
        const std::span<T> out = cached_output<T, 1, s_between>(n)[0];
        return made{[=, &d] {
                      const auto a = pointers(std::as_const(d.a).planes()), b = pointers(std::as_const(d.b).planes());
                      run_split(threads, n, [&](std::size_t s, std::size_t e) { f(a.data(), b.data(), out.data(), s, e); });
                    },
                    [=, &d] { return check.between(d, out); }, out.data()};
      });
  }

  for (const shape& sh : shapes)
    register_memcpy(sh.family, type_name<T>(), sh.read * sizeof(T), sh.written * sizeof(T), threads, n);
}

void register_algebra() {
  const bool peers = peers_supported();
  for (std::size_t n : sizes({1000, 32768, 1000000, 10000000}, {32768, 10000000}))
    for (std::size_t threads : thread_counts()) {
      register_type<float>(threads, n, peers);
      register_type<double>(threads, n, peers);
    }
}

}  // namespace

GIMBAL_BENCH_REGISTER(register_algebra);

}  // namespace gimbal_bench
