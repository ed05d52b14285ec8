// Peers of gimbal::euler_to_matrix (see peers.hpp). Built with GIMBAL_BENCH_PEER_ARCH.
#include <cmath>

#include <Eigen/Geometry>
#include <glm/glm.hpp>
#include <glm/gtx/euler_angles.hpp>

#include "peers.hpp"

namespace gimbal_bench::peers {

namespace {

template <class T>
void naive(const T* yaw, const T* pitch, const T* roll, T* const out[9], std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    const T cy = std::cos(yaw[i]), sy = std::sin(yaw[i]);
    const T cp = std::cos(pitch[i]), sp = std::sin(pitch[i]);
    const T cr = std::cos(roll[i]), sr = std::sin(roll[i]);
    out[0][i] = cy * cp;
    out[1][i] = cy * sp * sr - sy * cr;
    out[2][i] = cy * sp * cr + sy * sr;
    out[3][i] = sy * cp;
    out[4][i] = sy * sp * sr + cy * cr;
    out[5][i] = sy * sp * cr - cy * sr;
    out[6][i] = -sp;
    out[7][i] = cp * sr;
    out[8][i] = cp * cr;
  }
}

template <class T>
void eigen(const T* yaw, const T* pitch, const T* roll, T* const out[9], std::size_t begin, std::size_t end) {
  using angle_axis = Eigen::AngleAxis<T>;
  using vector3 = Eigen::Matrix<T, 3, 1>;
  for (std::size_t i = begin; i < end; ++i) {
    const Eigen::Matrix<T, 3, 3> m =
        (angle_axis(yaw[i], vector3::UnitZ()) * angle_axis(pitch[i], vector3::UnitY()) *
         angle_axis(roll[i], vector3::UnitX()))
            .toRotationMatrix();
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 3; ++col) out[3 * row + col][i] = m(row, col);
  }
}

template <class T>
void glm_loop(const T* yaw, const T* pitch, const T* roll, T* const out[9], std::size_t begin, std::size_t end) {
  for (std::size_t i = begin; i < end; ++i) {
    const glm::mat<4, 4, T> m = glm::eulerAngleZYX(yaw[i], pitch[i], roll[i]);
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 3; ++col) out[3 * row + col][i] = m[col][row];  // GLM is column-major
  }
}

}  // namespace

void naive_ypr(const float* y, const float* p, const float* r, float* const o[9], std::size_t b, std::size_t e) {
  naive(y, p, r, o, b, e);
}
void naive_ypr(const double* y, const double* p, const double* r, double* const o[9], std::size_t b, std::size_t e) {
  naive(y, p, r, o, b, e);
}
void eigen_ypr(const float* y, const float* p, const float* r, float* const o[9], std::size_t b, std::size_t e) {
  eigen(y, p, r, o, b, e);
}
void eigen_ypr(const double* y, const double* p, const double* r, double* const o[9], std::size_t b, std::size_t e) {
  eigen(y, p, r, o, b, e);
}
void glm_ypr(const float* y, const float* p, const float* r, float* const o[9], std::size_t b, std::size_t e) {
  glm_loop(y, p, r, o, b, e);
}
void glm_ypr(const double* y, const double* p, const double* r, double* const o[9], std::size_t b, std::size_t e) {
  glm_loop(y, p, r, o, b, e);
}

}  // namespace gimbal_bench::peers
