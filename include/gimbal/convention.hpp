// Euler-angle conventions: which three axes, in which order, about rotating or fixed axes.
//
// Every rotation in gimbal is *active* (it turns the vector, not the frame), about right-handed
// axes, acting on column vectors: v' = R v. Angles are in radians everywhere.
//
// A convention is written as scipy.spatial.transform.Rotation writes it:
//   "ZYX" (upper case) is intrinsic (rotating axes):  R = Rz(a) * Ry(b) * Rx(c)
//   "zyx" (lower case) is extrinsic (fixed axes):     R = Rx(c) * Ry(b) * Rz(a)
// i.e. intrinsic "PQR" with angles (a, b, c) is R = R_P(a) R_Q(b) R_R(c), and extrinsic "pqr" is
// R = R_r(c) R_q(b) R_p(a): the first angle always belongs to the first letter.
// The 6 Tait-Bryan sequences (three different axes) and the 6 proper Euler sequences (first and
// last axis the same) give 24 conventions in all.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace gimbal {

enum class axis : std::uint8_t { x = 0, y = 1, z = 2 };

enum class frame : std::uint8_t {
  intrinsic,  // rotating axes, upper case: "ZYX"
  extrinsic,  // fixed axes, lower case: "zyx"
};

class convention {
 public:
  // Throws std::invalid_argument (at compile time when constant-evaluated) when two adjacent axes
  // are equal: "ZZY" is not a rotation sequence.
  constexpr convention(axis first, axis second, axis third, frame kind)
      : axes_{first, second, third}, frame_{kind} {
    if (first == second || second == third) throw_repeated_axis();
  }

  // Parses "XYZ", "zyx", ...: three letters from x/y/z, all upper case (intrinsic) or all lower
  // case (extrinsic), no two adjacent letters equal. Anything else throws std::invalid_argument
  // naming the string and the accepted forms.
  static convention parse(std::string_view text);

  // All 24 conventions: the 12 intrinsic ones (XYZ XZY YXZ YZX ZXY ZYX XYX XZX YXY YZY ZXZ ZYZ),
  // then the same 12 extrinsic.
  static std::span<const convention, 24> all() noexcept;

  constexpr std::array<axis, 3> axes() const noexcept { return axes_; }
  constexpr frame kind() const noexcept { return frame_; }
  constexpr bool intrinsic() const noexcept { return frame_ == frame::intrinsic; }
  constexpr bool extrinsic() const noexcept { return frame_ == frame::extrinsic; }
  // Proper Euler (first axis == last axis, e.g. "ZXZ") as opposed to Tait-Bryan ("ZYX").
  constexpr bool proper_euler() const noexcept { return axes_[0] == axes_[2]; }

  // The same rotation as an intrinsic sequence: extrinsic "pqr" with (a, b, c) equals intrinsic
  // "RQP" with (c, b, a). Intrinsic conventions are returned unchanged.
  constexpr convention as_intrinsic() const noexcept {
    if (intrinsic()) return *this;
    return convention(axes_[2], axes_[1], axes_[0], frame::intrinsic);
  }

  // "ZYX" or "zyx".
  std::string name() const;

  friend constexpr bool operator==(const convention&, const convention&) = default;

 private:
  [[noreturn]] static void throw_repeated_axis();
  std::array<axis, 3> axes_;
  frame frame_;
};

// Yaw-pitch-roll, the aerospace and most engines' default: intrinsic "ZYX",
// R = Rz(yaw) * Ry(pitch) * Rx(roll); roll is applied first, then pitch, then yaw.
inline constexpr convention yaw_pitch_roll{axis::z, axis::y, axis::x, frame::intrinsic};

// Degree/radian conversion (gimbal itself takes radians only).
template <class T>
constexpr T radians(T degrees) noexcept {
  return degrees * static_cast<T>(0.017453292519943295769236907684886);
}
template <class T>
constexpr T degrees(T radians) noexcept {
  return radians * static_cast<T>(57.295779513082320876798154814105);
}

}  // namespace gimbal
