#include "trig_reduce.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace gimbal::detail {

namespace {
#include "trig_constants.inc"
}  // namespace

// Payne-Hanek: with x = m * 2^e (m a 53-bit integer), x * 2/pi mod 4 only needs the bits of 2/pi
// from weight 2^(1-e) downwards, because the higher ones contribute multiples of 4. Multiplying m by
// a 192-bit window of those bits gives the quadrant (2 bits) and at least 128 bits of fraction,
// enough for any double (the closest a double comes to a multiple of pi/2 is about 2^-61 relative,
// see Muller, "Elementary Functions", ch. 11).
reduced_angle reduce_half_pi(double x) noexcept {
  if (!std::isfinite(x)) return {std::numeric_limits<double>::quiet_NaN(), 0};
  if (std::fabs(x) <= 0.78539816339744830962) return {x, 0};

  __extension__ using u128 = unsigned __int128;
  __extension__ using i128 = __int128;
  const auto bits = std::bit_cast<std::uint64_t>(x);
  const bool negative = (bits >> 63) != 0;
  const int e = static_cast<int>((bits >> 52) & 0x7ff) - 1075;  // |x| = m * 2^e, here e >= -53
  const std::uint64_t m = (bits & ((std::uint64_t{1} << 52) - 1)) | (std::uint64_t{1} << 52);

  // Bit j of the padded table has weight 2^(63-j); the window starts at weight 2^(1-e), bit e + 62.
  const int start = e + 62;
  const int word = start / 64, offset = start % 64;
  std::uint64_t w[3];
  for (int k = 0; k < 3; ++k) {
    const std::uint64_t hi = two_over_pi_bits[word + k], lo = two_over_pi_bits[word + k + 1];
    w[k] = offset == 0 ? hi : (hi << offset) | (lo >> (64 - offset));
  }
  // 256-bit product m * (w0:w1:w2) in limbs l3:l2:l1:l0; the binary point is after bit 190.
  const u128 p0 = static_cast<u128>(m) * w[0], p1 = static_cast<u128>(m) * w[1], p2 = static_cast<u128>(m) * w[2];
  const std::uint64_t l0 = static_cast<std::uint64_t>(p2);
  const u128 t1 = (p2 >> 64) + static_cast<std::uint64_t>(p1);
  const std::uint64_t l1 = static_cast<std::uint64_t>(t1);
  const u128 t2 = (t1 >> 64) + (p1 >> 64) + static_cast<std::uint64_t>(p0);
  const std::uint64_t l2 = static_cast<std::uint64_t>(t2);

  int quadrant = static_cast<int>(l2 >> 62);
  // The 128 fraction bits below the quadrant, read as a signed number: a fraction >= 1/2 becomes
  // (fraction - 1), i.e. rounds to the nearest quadrant.
  const std::uint64_t f_hi = (l2 << 2) | (l1 >> 62), f_lo = (l1 << 2) | (l0 >> 62);
  const i128 f = static_cast<i128>((static_cast<u128>(f_hi) << 64) | f_lo);
  if (f < 0) quadrant += 1;
  // f / 2^128 as a double-double, times pi/2. Halved first so that rounding f_head up cannot
  // reach 2^127, which would not convert back to i128.
  const i128 half = f >> 1;
  const double f_head = static_cast<double>(half);
  const double f_tail = static_cast<double>(half - static_cast<i128>(f_head));
  const double hi = f_head * 0x1p-127, lo = f_tail * 0x1p-127;
  const double r_head = hi * half_pi_hi;
  const double r_err = std::fma(hi, half_pi_hi, -r_head);
  double r = r_head + (r_err + (hi * half_pi_lo + lo * half_pi_hi));
  if (negative) {
    r = -r;
    quadrant = -quadrant;
  }
  return {r, quadrant & 3};
}

}  // namespace gimbal::detail
