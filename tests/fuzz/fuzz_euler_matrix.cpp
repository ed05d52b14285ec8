// Differential fuzzing of gimbal::euler_to_matrix: arbitrary bytes become a type, a convention, a
// size, alignment offsets, a thread count and angles (NaN, Inf, denormals, huge included). Every
// target this CPU runs is compared with gimbal::reference within the documented bounds (1e-6
// absolute in float, 1e-14 in double; all 9 entries NaN for a non-finite angle), and the same call
// must give the same bits for any thread count, alignment, streaming choice, position in the batch,
// and whatever its neighbours hold (NaN isolation).
#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "fuzz_support.hpp"
#include "gimbal/gimbal.hpp"

namespace {

using namespace gimbal;
using gimbal::fuzz::byte_reader;

// Owns 12 planes with room for an offset of up to 15 elements each, so spans start unaligned.
template <class T>
struct planes_at {
  std::vector<T> storage[12];
  std::span<T> view[12];
  planes_at(std::size_t n, const std::uint8_t (&offsets)[12]) {
    for (int p = 0; p < 12; ++p) {
      storage[p].assign(n + 16, T(-7));
      view[p] = std::span<T>(storage[p].data() + offsets[p] % 16, n);
    }
  }
  matrix_planes<T> out() {
    matrix_planes<T> m;
    for (int e = 0; e < 9; ++e) m[e] = view[3 + e];
    return m;
  }
};

simd_target current_target = simd_target::scalar;  // named in failure messages

template <class T>
constexpr double bound = sizeof(T) == 4 ? 1e-6 : 1e-14;

// What a poisoned element holds: non-finite, or so large that its lane takes the slow reduction.
template <class T>
T poison_value(std::uint8_t kind) {
  using L = std::numeric_limits<T>;
  const T values[] = {L::quiet_NaN(), -L::quiet_NaN(), L::infinity(), -L::infinity(), L::max(), T(-1e30), L::signaling_NaN()};
  return values[kind % 7];
}

template <class T>
struct call {
  const convention& conv;
  const std::vector<T>& a;
  const std::vector<T>& b;
  const std::vector<T>& c;

  // Runs the call into fresh planes at the given offsets; returns the 9 planes, copied out.
  std::array<std::vector<T>, 9> run(const exec& options, const std::uint8_t (&offsets)[12], std::size_t first = 0) const {
    const std::size_t n = a.size() - first;
    planes_at<T> buf(n, offsets);
    std::copy(a.begin() + first, a.end(), buf.view[0].begin());
    std::copy(b.begin() + first, b.end(), buf.view[1].begin());
    std::copy(c.begin() + first, c.end(), buf.view[2].begin());
    euler_to_matrix<T>(conv, buf.view[0], buf.view[1], buf.view[2], buf.out(), options);
    std::array<std::vector<T>, 9> result;
    for (int e = 0; e < 9; ++e) result[e].assign(buf.view[3 + e].begin(), buf.view[3 + e].end());
    return result;
  }
};

template <class T>
void check_against_reference(const convention& conv, const std::vector<T>& a, const std::vector<T>& b,
                             const std::vector<T>& c, const std::array<std::vector<T>, 9>& m) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    const bool finite = std::isfinite(a[i]) && std::isfinite(b[i]) && std::isfinite(c[i]);
    const reference::matrix3 ref = reference::euler_to_matrix(conv, a[i], b[i], c[i]);
    for (int e = 0; e < 9; ++e) {
      const T got = m[e][i];
      if (!finite) {
        if (!std::isnan(got)) {
          std::fprintf(stderr, "target %s, %s, i=%zu, entry %d, angles (%a, %a, %a): got %a\n",
                       target_name(current_target).data(), conv.name().c_str(), i, e,
                       static_cast<double>(a[i]), static_cast<double>(b[i]), static_cast<double>(c[i]),
                       static_cast<double>(got));
          gimbal::fuzz::fail("a non-finite angle did not give NaN in all 9 entries");
        }
      } else if (!(std::fabs(static_cast<double>(got) - ref[e]) <= bound<T>)) {
        std::fprintf(stderr, "target %s, %s, i=%zu, entry %d, angles (%a, %a, %a): got %a, reference %a\n",
                     target_name(current_target).data(), conv.name().c_str(), i, e,
                     static_cast<double>(a[i]), static_cast<double>(b[i]), static_cast<double>(c[i]),
                     static_cast<double>(got), ref[e]);
        gimbal::fuzz::fail("entry outside the documented bound");
      }
    }
  }
}

template <class T>
void require_same(const std::array<std::vector<T>, 9>& x, const std::array<std::vector<T>, 9>& y, std::size_t y_first,
                  const char* what, const std::vector<bool>* skip = nullptr) {
  for (int e = 0; e < 9; ++e)
    for (std::size_t i = 0; i < y[e].size(); ++i) {
      if (skip && (*skip)[i + y_first]) continue;
      if (!gimbal::fuzz::same_bits(x[e][i + y_first], y[e][i])) {
        std::fprintf(stderr, "entry %d of element %zu differs: %a vs %a\n", e, i + y_first,
                     static_cast<double>(x[e][i + y_first]), static_cast<double>(y[e][i]));
        gimbal::fuzz::fail(what);
      }
    }
}

template <class T>
void fuzz_one(byte_reader& in) {
  const convention& conv = convention::all()[in.u8() % 24];
  const std::size_t n = gimbal::fuzz::decode_size(in);
  std::uint8_t offsets[12], other_offsets[12];
  for (auto& o : offsets) o = in.u8();
  for (auto& o : other_offsets) o = in.u8();
  const std::size_t threads = gimbal::fuzz::decode_threads(in.u8());
  const std::uint8_t poison_count = in.u8() % 4;
  std::uint32_t poison_at[3];
  std::uint8_t poison_kind[3];
  for (int p = 0; p < 3; ++p) poison_at[p] = in.u32(), poison_kind[p] = in.u8();
  const std::uint64_t seed = in.seed();
  const std::vector<T> a = gimbal::fuzz::decode_values<T>(in, n, seed);
  const std::vector<T> b = gimbal::fuzz::decode_values<T>(in, n, seed + 1);
  const std::vector<T> c = gimbal::fuzz::decode_values<T>(in, n, seed + 2);
  const call<T> base{conv, a, b, c};

  const std::uint8_t aligned[12] = {};
  for (simd_target t : gimbal::fuzz::targets_to_run()) {
    // Serial, at the decoded offsets: against the reference.
    const auto serial = base.run(exec{.threads = 1, .target = t}, offsets);
    current_target = t;
    check_against_reference(conv, a, b, c, serial);
    if (t == simd_target::scalar) continue;  // the rest is about the SIMD kernels' structure

    // Thread count, alignment and streaming stores must not change a bit.
    require_same(serial, base.run(exec{.threads = threads, .target = t}, aligned), 0, "thread count changed the result");
    require_same(serial, base.run(exec{.threads = 1, .target = t, .streaming_min_bytes = 0}, other_offsets), 0,
                 "alignment or streaming stores changed the result");
    // Position in the batch: the same elements one place earlier in their vectors.
    if (n > 1) require_same(serial, base.run(exec{.threads = 1, .target = t}, aligned, 1), 1, "position in the batch changed the result");

    // NaN isolation: poison a few elements; every other element keeps its bits.
    if (poison_count > 0 && n > 0) {
      std::vector<T> pa = a, pb = b, pc = c;
      std::vector<bool> poisoned(n, false);
      for (int p = 0; p < poison_count; ++p) {
        const std::size_t at = poison_at[p] % n;
        const T bad = poison_value<T>(poison_kind[p]);
        std::vector<T>* which[3] = {&pa, &pb, &pc};
        (*which[poison_kind[p] / 6 % 3])[at] = bad;
        poisoned[at] = true;
      }
      const call<T> bad_call{conv, pa, pb, pc};
      const auto with_poison = bad_call.run(exec{.threads = threads, .target = t}, offsets);
      require_same(serial, with_poison, 0, "a NaN/Inf/huge neighbour changed an element's result", &poisoned);
      check_against_reference(conv, pa, pb, pc, with_poison);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  byte_reader in(data, size);
  if (in.u8() & 1) fuzz_one<double>(in);
  else fuzz_one<float>(in);
  return 0;
}
