// gimbal::coordinate_frame, frame_map and the batched basis changes: validation, the plane
// permutation (done here, on the pointers), the kernels, the thread split.
#include "gimbal/frames.hpp"

#include <stdexcept>
#include <string>

#include "dispatch.hpp"
#include "euler_options.hpp"
#include "euler_pipeline.hpp"
#include "parallel.hpp"
#include "planes.hpp"
#include "validate.hpp"

namespace gimbal {

namespace {

constexpr std::string_view axis_names[6] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};

int axis_index(signed_axis a) noexcept { return static_cast<int>(a) / 2; }
int axis_sign(signed_axis a) noexcept { return static_cast<int>(a) % 2 ? -1 : 1; }
signed_axis make_axis(int index, int sign) noexcept { return static_cast<signed_axis>(2 * index + (sign < 0)); }

}  // namespace

std::string_view to_string(signed_axis a) noexcept { return axis_names[static_cast<int>(a) % 6]; }

signed_axis parse_signed_axis(std::string_view text) {
  std::string_view t = text;
  int sign = 1;
  if (!t.empty() && (t[0] == '+' || t[0] == '-')) {
    sign = t[0] == '-' ? -1 : 1;
    t.remove_prefix(1);
  }
  if (t.size() == 1) {
    const char c = t[0] >= 'A' && t[0] <= 'Z' ? static_cast<char>(t[0] - 'A' + 'a') : t[0];
    if (c >= 'x' && c <= 'z') return make_axis(c - 'x', sign);
  }
  throw std::invalid_argument("'" + std::string(text) + "' is not a signed axis: expected +X, -X, +Y, -Y, +Z or -Z (or x, y, z for +)");
}

coordinate_frame::coordinate_frame(signed_axis right, signed_axis up, signed_axis forward)
    : axes_{right, up, forward} {
  const int r = axis_index(right), u = axis_index(up), f = axis_index(forward);
  if (r == u || r == f || u == f)
    throw std::invalid_argument("coordinate_frame: right " + std::string(to_string(right)) + ", up " +
                                std::string(to_string(up)) + ", forward " + std::string(to_string(forward)) +
                                ": two directions lie on the same axis");
}

coordinate_frame coordinate_frame::from_up_forward(signed_axis up, signed_axis forward, handedness hand) {
  if (axis_index(up) == axis_index(forward))
    throw std::invalid_argument("coordinate_frame: up " + std::string(to_string(up)) + " and forward " +
                                std::string(to_string(forward)) + " lie on the same axis");
  const int remaining = 3 - axis_index(up) - axis_index(forward);
  const coordinate_frame positive(make_axis(remaining, 1), up, forward);
  return positive.hand() == hand ? positive : coordinate_frame(make_axis(remaining, -1), up, forward);
}

signed_permutation coordinate_frame::from_directions() const noexcept {
  // Column j is direction j (right, up, forward): row axis_index(axes_[j]) holds its sign there.
  signed_permutation m;
  for (std::uint8_t j = 0; j < 3; ++j) {
    const int row = axis_index(axes_[j]);
    m.source[row] = j;
    m.sign[row] = static_cast<std::int8_t>(axis_sign(axes_[j]));
  }
  return m;
}

// (right, up, forward) is a left-handed triple: M keeping its orientation (det +1) is left-handed.
handedness coordinate_frame::hand() const noexcept {
  return from_directions().determinant() > 0 ? handedness::left : handedness::right;
}

std::string coordinate_frame::description() const {
  return std::string(to_string(right())) + " right, " + std::string(to_string(up())) + " up, " +
         std::string(to_string(forward())) + " forward (" + (hand() == handedness::left ? "left" : "right") +
         "-handed)";
}

signed_permutation frame_map(const coordinate_frame& from, const coordinate_frame& to) noexcept {
  return from.from_directions().inverse().then(to.from_directions());
}

namespace {

// The input planes of S q S^T's quaternion: x_B[i] = det(S) sign[i] x_A[source[i]], w unchanged.
struct quat_map {
  std::array<std::uint8_t, 4> source;
  detail::plane_negation negation;
};
quat_map quat_map_of(const signed_permutation& s) noexcept {
  quat_map m{{s.source[0], s.source[1], s.source[2], 3}, {}};
  const int det = s.determinant();
  for (int i = 0; i < 3; ++i) m.negation.negate[i] = det * s.sign[i] < 0;
  return m;
}

}  // namespace

template <real T>
void map_matrices(const signed_permutation& s, matrix_planes<const T> in, matrix_planes<std::type_identity_t<T>> out,
                  const exec& options) {
  detail::arg inputs[9], outputs[9];
  detail::name_planes(inputs, in, detail::matrix_in_names);
  detail::name_planes(outputs, out, detail::matrix_out_names);
  detail::require_batch("map_matrices", outputs, inputs, in[0].size(), "m[0]");
  // (S R S^T)(i, j) = sign[i] sign[j] R(source[i], source[j]).
  std::array<const T*, 9> src;
  detail::plane_negation negation{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      src[3 * i + j] = in[3 * s.source[i] + s.source[j]].data();
      negation.negate[3 * i + j] = s.sign[i] * s.sign[j] < 0;
    }
  const auto kernel = detail::select_table(options.target).of<T>().map_matrix;
  detail::run_planes<T, 9, 9>(in[0].size(), options, src, detail::data_of(out),
                              [&](const T* const* p, T* const* dst, std::size_t n) { kernel(p, dst, n, negation); });
}

template <real T>
void map_quats(const signed_permutation& s, quat_planes<const T> in, quat_planes<std::type_identity_t<T>> out,
               const exec& options) {
  detail::arg inputs[4], outputs[4];
  detail::name_planes(inputs, in, detail::quat_in_names);
  detail::name_planes(outputs, out, detail::quat_out_names);
  detail::require_batch("map_quats", outputs, inputs, in[0].size(), "q[0]");
  const quat_map m = quat_map_of(s);
  const std::array<const T*, 4> src = {in[m.source[0]].data(), in[m.source[1]].data(), in[m.source[2]].data(),
                                       in[3].data()};
  const auto kernel = detail::select_table(options.target).of<T>().map_quat;
  detail::run_planes<T, 4, 4>(in[0].size(), options, src, detail::data_of(out),
                              [&](const T* const* p, T* const* dst, std::size_t n) {
                                kernel(p, dst, n, rotation_tolerance, m.negation);
                              });
}

template <real T>
void map_points(const signed_permutation& s, std::span<const std::type_identity_t<T>> xyz_in, std::span<T> xyz_out,
                const exec& options) {
  rotate_packed<T>(s.matrix<T>(), xyz_in, xyz_out, options);
}

template <real T>
void map_euler(const convention& from, const coordinate_frame& from_frame, const convention& to,
               const coordinate_frame& to_frame, std::span<const std::type_identity_t<T>> a,
               std::span<const std::type_identity_t<T>> b, std::span<const std::type_identity_t<T>> c,
               std::span<std::type_identity_t<T>> a_out, std::span<std::type_identity_t<T>> b_out,
               std::span<std::type_identity_t<T>> c_out, std::span<std::uint8_t> lock, const euler_options& options,
               const exec& run) {
  constexpr const char* fn = "map_euler";
  const auto params = detail::resolve_euler_options<T>(fn, to, options);
  const auto& table = detail::select_table(run.target).of<T>();
  const auto to_quat = table.euler_to_quat[detail::sequence_index(from.as_intrinsic())];
  const auto map_quat = table.map_quat;
  const auto to_euler = table.quat_to_euler[detail::sequence_index(to.as_intrinsic())];
  const signed_permutation s = frame_map(from_frame, to_frame);
  const bool same_frame = s.is_identity();  // then this is convert_euler
  const quat_map m = quat_map_of(s);
  std::array<std::span<const T>, 3> in{a, b, c};
  if (from.extrinsic()) std::swap(in[0], in[2]);  // extrinsic "pqr" (a, b, c) is intrinsic "RQP" (c, b, a)
  const char* const in_names[3] = {from.extrinsic() ? "c" : "a", "b", from.extrinsic() ? "a" : "c"};
  detail::decompose_planes<T, 3>(
      fn, to, in, in_names, a_out, b_out, c_out, lock, run,
      [&](const T* const* src, T* const* dst, std::uint8_t* flags, std::size_t n) {
        const T* const angles[3] = {src[0], src[1], src[2]};
        detail::through_quaternions<T, 3>(angles, dst, flags, n, to_euler, params,
                                          [&](const T* const* ap, T* const* qp, std::size_t count) {
                                            to_quat(ap, qp, count, false);
                                            if (same_frame) return;
                                            // In place, each batch loaded before it is stored.
                                            const T* const mapped[4] = {qp[m.source[0]], qp[m.source[1]],
                                                                        qp[m.source[2]], qp[3]};
                                            map_quat(mapped, qp, count, rotation_tolerance, m.negation);
                                          });
      });
}

#define GIMBAL_FRAMES_INSTANTIATE(T)                                                                                \
  template void map_matrices<T>(const signed_permutation&, matrix_planes<const T>, matrix_planes<T>, const exec&); \
  template void map_quats<T>(const signed_permutation&, quat_planes<const T>, quat_planes<T>, const exec&);         \
  template void map_points<T>(const signed_permutation&, std::span<const T>, std::span<T>, const exec&);            \
  template void map_euler<T>(const convention&, const coordinate_frame&, const convention&, const coordinate_frame&, \
                             std::span<const T>, std::span<const T>, std::span<const T>, std::span<T>, std::span<T>, \
                             std::span<T>, std::span<std::uint8_t>, const euler_options&, const exec&);
GIMBAL_FRAMES_INSTANTIATE(float)
GIMBAL_FRAMES_INSTANTIATE(double)
#undef GIMBAL_FRAMES_INSTANTIATE

}  // namespace gimbal
