// gimbal::euler_to_quat, quat_to_matrix, matrix_to_quat: validation, the kernel, the thread split.
#include "gimbal/quaternion.hpp"

#include <utility>

#include "dispatch.hpp"
#include "parallel.hpp"
#include "planes.hpp"
#include "validate.hpp"

namespace gimbal {

template <real T>
void euler_to_quat(const convention& conv, std::span<const std::type_identity_t<T>> a,
                   std::span<const std::type_identity_t<T>> b, std::span<const std::type_identity_t<T>> c,
                   quat_planes<T> out, const exec& options) {
  const detail::arg inputs[3] = {{"a", a}, {"b", b}, {"c", c}};
  detail::arg outputs[4];
  detail::name_planes(outputs, out, detail::quat_out_names);
  detail::require_batch("euler_to_quat", outputs, inputs, a.size(), "a");
  const auto& table = detail::select_table(options.target).of<T>();
  if (conv.extrinsic()) std::swap(a, c);  // extrinsic "pqr" (a, b, c) is intrinsic "RQP" (c, b, a)
  const auto kernel = table.euler_to_quat[detail::sequence_index(conv.as_intrinsic())];
  // The default never streams: measured on the Zen 5 machine (2026-12-18, N = 10^7 float, 15
  // interleaved repetitions of each variant, medians), non-temporal stores ran 0.81x as fast as
  // normal ones on a quat_buffer's planes and 0.89x on four page-congruent std::vectors at about
  // 19:30 UTC, on one thread and on two; at 19:41, memory slower, 0.79-0.89x on one thread and
  // 1.12-1.16x on two. The kernel is compute-bound and normal stores mostly keep up with it.
  // An explicit exec::streaming_min_bytes is honoured (all four planes with the same alignment
  // phase, as euler_to_matrix).
  const std::size_t out_bytes = 4 * a.size() * sizeof(T);
  const bool stream = options.streaming_min_bytes != exec::use_default_streaming &&
                      out_bytes >= options.streaming_min_bytes;
  detail::run_planes<T, 3, 4>(a.size(), options, {a.data(), b.data(), c.data()}, detail::data_of(out),
                              [&](const T* const* in, T* const* dst, std::size_t n) { kernel(in, dst, n, stream); });
}

template <real T>
void quat_to_matrix(quat_planes<const T> q, matrix_planes<std::type_identity_t<T>> out, const exec& options) {
  detail::arg inputs[4], outputs[9];
  detail::name_planes(inputs, q, detail::quat_in_names);
  detail::name_planes(outputs, out, detail::matrix_out_names);
  detail::require_batch("quat_to_matrix", outputs, inputs, q[0].size(), "q[0]");
  const auto kernel = detail::select_table(options.target).of<T>().quat_to_matrix;
  detail::run_planes<T, 4, 9>(q[0].size(), options, detail::data_of(q), detail::data_of(out),
                              [&](const T* const* in, T* const* dst, std::size_t n) {
                                kernel(in, dst, n, rotation_tolerance);
                              });
}

template <real T>
void matrix_to_quat(matrix_planes<const T> m, quat_planes<std::type_identity_t<T>> out, const exec& options) {
  detail::arg inputs[9], outputs[4];
  detail::name_planes(inputs, m, detail::matrix_in_names);
  detail::name_planes(outputs, out, detail::quat_out_names);
  detail::require_batch("matrix_to_quat", outputs, inputs, m[0].size(), "m[0]");
  const auto kernel = detail::select_table(options.target).of<T>().matrix_to_quat;
  detail::run_planes<T, 9, 4>(m[0].size(), options, detail::data_of(m), detail::data_of(out),
                              [&](const T* const* in, T* const* dst, std::size_t n) {
                                kernel(in, dst, n, rotation_tolerance);
                              });
}

#define GIMBAL_QUATERNION_INSTANTIATE(T)                                                                            \
  template void euler_to_quat<T>(const convention&, std::span<const T>, std::span<const T>, std::span<const T>,    \
                                 quat_planes<T>, const exec&);                                                      \
  template void quat_to_matrix<T>(quat_planes<const T>, matrix_planes<T>, const exec&);                             \
  template void matrix_to_quat<T>(matrix_planes<const T>, quat_planes<T>, const exec&);
GIMBAL_QUATERNION_INSTANTIATE(float)
GIMBAL_QUATERNION_INSTANTIATE(double)
#undef GIMBAL_QUATERNION_INSTANTIATE

}  // namespace gimbal
