#include "gimbal/reference.hpp"

#include <cmath>
#include <limits>

namespace gimbal::reference {

matrix3 axis_rotation(axis about, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  switch (about) {
    case axis::x: return {1, 0, 0, 0, c, -s, 0, s, c};
    case axis::y: return {c, 0, s, 0, 1, 0, -s, 0, c};
    case axis::z: return {c, -s, 0, s, c, 0, 0, 0, 1};
  }
  return {};
}

matrix3 multiply(const matrix3& m, const matrix3& n) {
  matrix3 out{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      double sum = 0;
      for (int k = 0; k < 3; ++k) sum += m[3 * r + k] * n[3 * k + c];
      out[3 * r + c] = sum;
    }
  return out;
}

matrix3 euler_to_matrix(const convention& conv, double a, double b, double c) {
  if (!std::isfinite(a) || !std::isfinite(b) || !std::isfinite(c)) {
    matrix3 nan;
    nan.fill(std::numeric_limits<double>::quiet_NaN());
    return nan;
  }
  const auto ax = conv.axes();
  const matrix3 first = axis_rotation(ax[0], a), second = axis_rotation(ax[1], b), third = axis_rotation(ax[2], c);
  // Intrinsic: R_P(a) R_Q(b) R_R(c). Extrinsic: the first rotation is about a fixed axis and so is
  // applied first: R_r(c) R_q(b) R_p(a).
  return conv.intrinsic() ? multiply(multiply(first, second), third) : multiply(multiply(third, second), first);
}

}  // namespace gimbal::reference
