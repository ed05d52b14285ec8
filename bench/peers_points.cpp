// Peers of gimbal::rotate_packed (declared in bench_points.cpp, which owns them: peers.hpp is the
// matrix family's). Built with GIMBAL_BENCH_PEER_ARCH like every peers_*.cpp, so they may use
// AVX-512 as the library does. Each rotates packed xyz points [begin, end) by one row-major R.
#include <cstddef>

#include <Eigen/Core>
#include <glm/glm.hpp>

namespace gimbal_bench::peers {

// The loop a user writes first (GCC auto-vectorizes it at -O2 with the peer flags... or not).
void naive_rotate_packed(const float* R, const float* in, float* out, std::size_t begin, std::size_t end) {
  const float r0 = R[0], r1 = R[1], r2 = R[2], r3 = R[3], r4 = R[4], r5 = R[5], r6 = R[6], r7 = R[7], r8 = R[8];
  for (std::size_t i = begin; i < end; ++i) {
    const float x = in[3 * i], y = in[3 * i + 1], z = in[3 * i + 2];
    out[3 * i] = r0 * x + r1 * y + r2 * z;
    out[3 * i + 1] = r3 * x + r4 * y + r5 * z;
    out[3 * i + 2] = r6 * x + r7 * y + r8 * z;
  }
}

// Eigen: Matrix3f * Matrix3Xf over the subrange (Map of the packed memory, noalias).
void eigen_rotate_packed(const float* R, const float* in, float* out, std::size_t begin, std::size_t end) {
  const Eigen::Matrix3f m = Eigen::Map<const Eigen::Matrix<float, 3, 3, Eigen::RowMajor>>(R);
  const auto count = static_cast<Eigen::Index>(end - begin);
  const Eigen::Map<const Eigen::Matrix3Xf> points(in + 3 * begin, 3, count);
  Eigen::Map<Eigen::Matrix3Xf> result(out + 3 * begin, 3, count);
  result.noalias() = m * points;
}

// GLM: glm::mat3 * glm::vec3 per point (glm is column-major: built from R's rows transposed).
void glm_rotate_packed(const float* R, const float* in, float* out, std::size_t begin, std::size_t end) {
  const glm::mat3 m(R[0], R[3], R[6], R[1], R[4], R[7], R[2], R[5], R[8]);
  const auto* src = reinterpret_cast<const glm::vec3*>(in);
  auto* dst = reinterpret_cast<glm::vec3*>(out);
  for (std::size_t i = begin; i < end; ++i) dst[i] = m * src[i];
}

}  // namespace gimbal_bench::peers
