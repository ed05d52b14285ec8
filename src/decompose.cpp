// gimbal::matrix_to_euler, quat_to_euler, convert_euler, unwrap_euler: validation, the kernels,
// the thread split, and the (serial) unwrapping.
#include "gimbal/decompose.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include "dispatch.hpp"
#include "euler_options.hpp"
#include "euler_pipeline.hpp"
#include "gimbal/reference.hpp"
#include "planes.hpp"
#include "validate.hpp"

namespace gimbal {

template <real T>
void quat_to_euler(const convention& conv, quat_planes<const T> q, std::span<std::type_identity_t<T>> a,
                   std::span<std::type_identity_t<T>> b, std::span<std::type_identity_t<T>> c,
                   std::span<std::uint8_t> lock, const euler_options& options, const exec& run) {
  constexpr const char* fn = "quat_to_euler";
  const auto params = detail::resolve_euler_options<T>(fn, conv, options);
  const auto kernel = detail::select_table(run.target).of<T>().quat_to_euler[detail::sequence_index(conv.as_intrinsic())];
  detail::decompose_planes<T, 4>(fn, conv, q, detail::quat_in_names, a, b, c, lock, run,
                         [&](const T* const* src, T* const* dst, std::uint8_t* flags, std::size_t n) {
                           kernel(src, dst, flags, n, params);
                         });
}

template <real T>
void matrix_to_euler(const convention& conv, matrix_planes<const T> m, std::span<std::type_identity_t<T>> a,
                     std::span<std::type_identity_t<T>> b, std::span<std::type_identity_t<T>> c,
                     std::span<std::uint8_t> lock, const euler_options& options, const exec& run) {
  constexpr const char* fn = "matrix_to_euler";
  const auto params = detail::resolve_euler_options<T>(fn, conv, options);
  const auto kernel = detail::select_table(run.target).of<T>().matrix_to_euler[detail::sequence_index(conv.as_intrinsic())];
  detail::decompose_planes<T, 9>(fn, conv, m, detail::matrix_in_names, a, b, c, lock, run,
                         [&](const T* const* src, T* const* dst, std::uint8_t* flags, std::size_t n) {
                           kernel(src, dst, flags, n, params);
                         });
}

template <real T>
void convert_euler(const convention& from, const convention& to, std::span<const std::type_identity_t<T>> a,
                   std::span<const std::type_identity_t<T>> b, std::span<const std::type_identity_t<T>> c,
                   std::span<std::type_identity_t<T>> a_out, std::span<std::type_identity_t<T>> b_out,
                   std::span<std::type_identity_t<T>> c_out, std::span<std::uint8_t> lock,
                   const euler_options& options, const exec& run) {
  constexpr const char* fn = "convert_euler";
  const auto params = detail::resolve_euler_options<T>(fn, to, options);
  const auto& table = detail::select_table(run.target).of<T>();
  const auto to_quat = table.euler_to_quat[detail::sequence_index(from.as_intrinsic())];
  const auto to_euler = table.quat_to_euler[detail::sequence_index(to.as_intrinsic())];
  std::array<std::span<const T>, 3> in{a, b, c};
  if (from.extrinsic()) std::swap(in[0], in[2]);  // extrinsic "pqr" (a, b, c) is intrinsic "RQP" (c, b, a)
  const char* const in_names[3] = {from.extrinsic() ? "c" : "a", "b", from.extrinsic() ? "a" : "c"};
  detail::decompose_planes<T, 3>(fn, to, in, in_names, a_out, b_out, c_out, lock, run,
                         [&](const T* const* src, T* const* dst, std::uint8_t* flags, std::size_t n) {
                           const T* const angles[3] = {src[0], src[1], src[2]};
                           detail::through_quaternions<T, 3>(angles, dst, flags, n, to_euler, params,
                                                     [&](const T* const* ap, T* const* qp, std::size_t count) {
                                                       to_quat(ap, qp, count, false);
                                                     });
                         });
}

// ---- Unwrapping ----

namespace {

constexpr double two_pi = 2 * std::numbers::pi;

// x + 2 pi k nearest to `near`.
double nearest_turn(double x, double near) { return x + two_pi * std::nearbyint((near - x) / two_pi); }

struct triple {
  double a, b, c;
};

double distance2(const triple& u, const triple& v) {
  return (u.a - v.a) * (u.a - v.a) + (u.b - v.b) * (u.b - v.b) + (u.c - v.c) * (u.c - v.c);
}

// At a singular middle angle b0, R(a, b0, c) depends on a + sign * c only: +1 or -1, found by
// trying (an orientation-independent fact of the convention, checked on the reference's matrices).
double determined_sign(const convention& conv, double b0) {
  const reference::matrix3 base = reference::euler_to_matrix(conv, 0.3, b0, 0.2);
  const reference::matrix3 moved = reference::euler_to_matrix(conv, 0.4, b0, 0.1);  // a + c kept
  double diff = 0;
  for (int e = 0; e < 9; ++e) diff = std::max(diff, std::abs(base[e] - moved[e]));
  return diff < 1e-9 ? 1 : -1;
}

}  // namespace

template <real T>
void unwrap_euler(const convention& conv, std::span<T> a, std::span<T> b, std::span<T> c,
                  const euler_options& options) {
  constexpr const char* fn = "unwrap_euler";
  const detail::arg args[3] = {{"a", a}, {"b", b}, {"c", c}};
  detail::require_batch(fn, args, {}, a.size(), "a");
  const double threshold = detail::resolve_euler_options<T>(fn, conv, options).threshold;
  const bool proper = conv.proper_euler();
  constexpr double pi = std::numbers::pi;
  // The singular middle angles and, at each, the sign s of the determined combination a + s c.
  const double singular[2] = {proper ? 0.0 : pi / 2, proper ? pi : -pi / 2};
  const double sign[2] = {determined_sign(conv, singular[0]), determined_sign(conv, singular[1])};

  bool have_previous = false;
  triple previous{};
  for (std::size_t i = 0; i < a.size(); ++i) {
    const triple in{a[i], b[i], c[i]};
    if (!std::isfinite(in.a) || !std::isfinite(in.b) || !std::isfinite(in.c)) continue;
    if (!have_previous) {
      previous = in, have_previous = true;
      continue;
    }
    // The two branches, each angle by whole turns nearest to the previous sample.
    const triple branches[2] = {in, proper ? triple{in.a + pi, -in.b, in.c + pi} : triple{in.a + pi, pi - in.b, in.c + pi}};
    triple best{};
    double best_d = INFINITY;
    for (const triple& t : branches) {
      const triple shifted{nearest_turn(t.a, previous.a), nearest_turn(t.b, previous.b), nearest_turn(t.c, previous.c)};
      const double d = distance2(shifted, previous);
      if (d < best_d) best_d = d, best = shifted;
    }
    // In the lock window only a + s c is determined: move along (1, -s), keeping it, to the split
    // nearest to the previous sample (the change shared by a and c).
    for (int k = 0; k < 2; ++k) {
      const double to_lock = std::abs(std::remainder(best.b - singular[k], two_pi));
      if (to_lock <= threshold) {
        const double s = sign[k];
        const double t = ((previous.a - best.a) - s * (previous.c - best.c)) / 2;
        best.a += t;
        best.c -= s * t;
        break;
      }
    }
    a[i] = static_cast<T>(best.a), b[i] = static_cast<T>(best.b), c[i] = static_cast<T>(best.c);
    previous = {static_cast<double>(a[i]), static_cast<double>(b[i]), static_cast<double>(c[i])};
  }
}

#define GIMBAL_DECOMPOSE_INSTANTIATE(T)                                                                             \
  template void matrix_to_euler<T>(const convention&, matrix_planes<const T>, std::span<T>, std::span<T>,          \
                                   std::span<T>, std::span<std::uint8_t>, const euler_options&, const exec&);       \
  template void quat_to_euler<T>(const convention&, quat_planes<const T>, std::span<T>, std::span<T>, std::span<T>, \
                                 std::span<std::uint8_t>, const euler_options&, const exec&);                       \
  template void convert_euler<T>(const convention&, const convention&, std::span<const T>, std::span<const T>,     \
                                 std::span<const T>, std::span<T>, std::span<T>, std::span<T>,                      \
                                 std::span<std::uint8_t>, const euler_options&, const exec&);                       \
  template void unwrap_euler<T>(const convention&, std::span<T>, std::span<T>, std::span<T>, const euler_options&);
GIMBAL_DECOMPOSE_INSTANTIATE(float)
GIMBAL_DECOMPOSE_INSTANTIATE(double)
#undef GIMBAL_DECOMPOSE_INSTANTIATE

}  // namespace gimbal
