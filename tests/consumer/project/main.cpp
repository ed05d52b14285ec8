// A consumer of the installed package: one batch through the public API, checked against the
// public reference; prints what run_consumer.cmake looks for.
#include <gimbal/gimbal.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

int main() {
  std::printf("active target: %s\n", std::string(gimbal::active_target()).c_str());

  const std::size_t n = 1000;
  gimbal::vec3_buffer<float> angles(n);  // yaw, pitch, roll
  for (std::size_t i = 0; i < n; ++i) {
    angles[0][i] = gimbal::radians(90.0f) + 0.001f * static_cast<float>(i);
    angles[1][i] = -0.0005f * static_cast<float>(i);
    angles[2][i] = 0.002f * static_cast<float>(i);
  }
  gimbal::matrix_buffer<float> rotations(n);
  const auto& in = angles;
  gimbal::euler_to_matrix<float>(gimbal::yaw_pitch_roll, in[0], in[1], in[2], rotations.planes());

  double worst = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto want = gimbal::reference::euler_to_matrix(gimbal::yaw_pitch_roll, angles[0][i], angles[1][i], angles[2][i]);
    for (std::size_t e = 0; e < 9; ++e) worst = std::fmax(worst, std::fabs(rotations[e][i] - want[e]));
  }
  if (!(worst <= 1e-6)) {
    std::printf("error %g against the reference\n", worst);
    return 1;
  }
  // Element 0 is a pure 90 degree yaw: the first column, R x, is the y axis.
  auto rounded = [](float v) { return static_cast<int>(std::lround(v)); };
  std::printf("yaw 90 deg maps x to (%d, %d, %d)\n", rounded(rotations[gimbal::entry(0, 0)][0]),
              rounded(rotations[gimbal::entry(1, 0)][0]), rounded(rotations[gimbal::entry(2, 0)][0]));
  std::printf("consumer ok\n");
  return 0;
}
