// Shared by the fuzz targets: turning arbitrary bytes into sizes, offsets and values (edge cases
// included), and the bounds every result is checked against. Built into libFuzzer targets with
// clang (GIMBAL_BUILD_FUZZERS) and into replay executables that ctest runs on the committed corpus.
#pragma once

#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <vector>

#include "../ulp.hpp"
#include "gimbal/exec.hpp"

namespace gimbal::fuzz {

// Reads fields from the fuzzer's bytes; past the end it returns zeros, so every input decodes.
class byte_reader {
 public:
  byte_reader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint8_t u8() { return pos_ < size_ ? data_[pos_++] : 0; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(u8() | (u8() << 8)); }
  std::uint32_t u32() { return u16() | (static_cast<std::uint32_t>(u16()) << 16); }
  std::uint64_t u64() { return u32() | (static_cast<std::uint64_t>(u32()) << 32); }
  bool empty() const { return pos_ >= size_; }
  std::uint64_t seed() const {  // a hash of all bytes, for the values past the end of the input
    std::uint64_t h = 0x9e3779b97f4a7c15ull ^ size_;
    for (std::size_t i = 0; i < size_; ++i) h = (h ^ data_[i]) * 0x100000001b3ull;
    return h;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

// splitmix64: deterministic filler once the input bytes run out.
struct filler {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
};

// The edge cases every value decoder can produce: zeros, NaNs, infinities, denormals, the extremes,
// values next to the fast-path limits of sincos and next to multiples of pi/2.
template <class T>
T special_value(unsigned which) {
  using L = std::numeric_limits<T>;
  const T table[] = {T(0),
                     -T(0),
                     L::quiet_NaN(),
                     -L::quiet_NaN(),
                     L::infinity(),
                     -L::infinity(),
                     L::denorm_min(),
                     -L::denorm_min(),
                     L::min() * T(0.5),  // a mid-range denormal
                     L::min(),
                     L::max(),
                     -L::max(),
                     L::epsilon(),
                     T(1.5707963267948966),   // pi/2
                     T(3.141592653589793),    // pi
                     T(-4.71238898038469),    // -3 pi/2
                     T(8192),                 // float fast-path limit
                     std::nextafter(T(8192), T(1e9)),
                     T(1048576),              // double fast-path limit
                     std::nextafter(T(1048576), T(1e9)),
                     T(1e6),
                     T(1e22),
                     T(1e30),
                     T(3e38),
                     T(102940.0),  // a float close to a multiple of pi/2
                     T(5.0e22),
                     L::signaling_NaN()};
  return table[which % (sizeof(table) / sizeof(table[0]))];
}

// One value: the tag byte chooses small angles, raw bit patterns (any float at all), log-uniform
// magnitudes, or an edge case.
template <class T>
T decode_value(std::uint8_t tag, std::uint64_t payload) {
  using U = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;
  switch (tag % 8) {
    case 0:
    case 1:
    case 2: {  // ordinary angles in [-8, 8]
      const double unit = static_cast<double>(payload & 0xffffffffu) / 4294967296.0;
      return static_cast<T>(16.0 * unit - 8.0);
    }
    case 3:
    case 4: return std::bit_cast<T>(static_cast<U>(payload));  // any bit pattern
    case 5: {  // log-uniform over the whole finite range, either sign
      const int max_exp = std::numeric_limits<T>::max_exponent;
      const int min_exp = std::numeric_limits<T>::min_exponent - std::numeric_limits<T>::digits;
      const int e = min_exp + static_cast<int>((payload >> 32) % static_cast<std::uint64_t>(max_exp - min_exp));
      const double m = 1.0 + static_cast<double>(payload & 0xffffffu) / 16777216.0;
      T v = static_cast<T>(std::ldexp(m, e));
      if (!std::isfinite(v)) v = std::numeric_limits<T>::max();
      return (payload >> 31) & 1 ? -v : v;
    }
    case 6: {  // next to a multiple of pi/2, a few ulps off
      const double k = static_cast<double>((payload >> 8) % 2000000) - 1000000.0;
      T v = static_cast<T>(k * 1.5707963267948966);
      for (unsigned s = payload & 7; s-- > 0;) v = std::nextafter(v, (payload & 8) ? T(1e30) : T(-1e30));
      return v;
    }
    default: return special_value<T>(static_cast<unsigned>(payload));
  }
}

// n values: decoded from the input while it lasts, then from a filler seeded by the input.
template <class T>
std::vector<T> decode_values(byte_reader& in, std::size_t n, std::uint64_t seed) {
  std::vector<T> out(n);
  filler more{seed};
  for (std::size_t i = 0; i < n; ++i) {
    if (!in.empty()) {
      const std::uint8_t tag = in.u8();
      out[i] = decode_value<T>(tag, in.u64());
    } else {
      const std::uint64_t r = more.next();
      out[i] = decode_value<T>(static_cast<std::uint8_t>(r >> 56), more.next());
    }
  }
  return out;
}

// Batch sizes: mostly small (all the tails), sometimes past the threading threshold and chunk
// boundaries (the grid is 8192 elements).
inline std::size_t decode_size(byte_reader& in) {
  const std::uint8_t mode = in.u8();
  const std::uint16_t v = in.u16();
  switch (mode % 8) {
    case 0:
    case 1:
    case 2:
    case 3: return v % 40;
    case 4:
    case 5: return v % 2100;
    case 6: return 8192 * (1 + v % 5) + (v >> 8) % 17 - 8;  // next to chunk boundaries
    default: return 16384 + v % 24000;                        // threaded
  }
}

// Threads for a call: 1 (serial), 2, 3 or 0 (all).
inline std::size_t decode_threads(std::uint8_t b) {
  constexpr std::size_t choices[] = {1, 2, 0, 3};
  return choices[b % 4];
}

// Targets this CPU runs (scalar included).
inline std::vector<simd_target> targets_to_run() {
  std::vector<simd_target> out;
  for (simd_target t : compiled_targets())
    if (target_supported(t)) out.push_back(t);
  return out;
}

// Fails the run loudly, with what went wrong, the way libFuzzer expects (abort: it saves the input).
[[noreturn]] inline void fail(const char* what) {
  std::fprintf(stderr, "fuzz check failed: %s\n", what);
  std::fflush(stderr);
  std::abort();
}

template <class T>
bool same_bits(T x, T y) {
  return std::memcmp(&x, &y, sizeof(T)) == 0;
}

}  // namespace gimbal::fuzz
