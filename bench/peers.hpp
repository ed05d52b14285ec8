// The peers gimbal is compared with, as plain functions over raw pointers and a subrange.
//
// Their definitions live in peers_*.cpp, built with GIMBAL_BENCH_PEER_ARCH (x86-64-v4 by default:
// the peers may use AVX-512 as the library does). This header must stay free of inline code that
// the portable translation units would also instantiate (no Eigen, GLM, TBB or benchmark headers),
// so that no AVX-512 copy of a shared inline function can be picked by the linker for them.
#pragma once

#include <cstddef>

namespace gimbal_bench::peers {

// The x86-64 micro-architecture level the peer code was compiled for: 1 (baseline), 2, 3 (AVX2,
// FMA, BMI2), 4 (AVX-512 F/CD/BW/DQ/VL). Defined in peers_isa.cpp.
extern const int isa_level;

// Yaw-pitch-roll ("ZYX", R = Rz(yaw) Ry(pitch) Rx(roll)) for i in [begin, end), written into
// out[3*row+col][i] (row-major planes, as gimbal::euler_to_matrix writes them).
//   naive: std::sin/std::cos of each angle and the 9 products, the loop a user writes first
//   eigen: (AngleAxis(yaw, Z) * AngleAxis(pitch, Y) * AngleAxis(roll, X)).toRotationMatrix()
//   glm:   glm::eulerAngleZYX(yaw, pitch, roll), the upper 3x3 of the 4x4
void naive_ypr(const float* yaw, const float* pitch, const float* roll, float* const out[9], std::size_t begin,
               std::size_t end);
void naive_ypr(const double* yaw, const double* pitch, const double* roll, double* const out[9], std::size_t begin,
               std::size_t end);
void eigen_ypr(const float* yaw, const float* pitch, const float* roll, float* const out[9], std::size_t begin,
               std::size_t end);
void eigen_ypr(const double* yaw, const double* pitch, const double* roll, double* const out[9], std::size_t begin,
               std::size_t end);
void glm_ypr(const float* yaw, const float* pitch, const float* roll, float* const out[9], std::size_t begin,
             std::size_t end);
void glm_ypr(const double* yaw, const double* pitch, const double* roll, double* const out[9], std::size_t begin,
             std::size_t end);

}  // namespace gimbal_bench::peers
