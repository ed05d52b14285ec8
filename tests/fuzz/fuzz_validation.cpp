// Fuzzing the argument checks: arbitrary bytes place the spans of one call anywhere in a small
// arena, with sizes that may not match, null data pointers and overlaps, and pick a target that the
// CPU may not run. The contract (include/gimbal/matrix.hpp, trig.hpp): a call whose arguments are
// wrong throws std::invalid_argument naming the function, before writing anything (the whole
// arena keeps its bytes); a call whose arguments are right does not throw, writes exactly its
// outputs and nothing else, and gets the reference's results.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "gimbal/gimbal.hpp"

namespace {

using namespace gimbal;
using gimbal::fuzz::byte_reader;

constexpr std::size_t arena_bytes = 4096;

struct placed {
  std::size_t offset;  // in elements from the arena start
  std::size_t count;
  bool null;
};

template <class T>
struct arena {
  alignas(64) std::uint8_t bytes[arena_bytes];
  static constexpr std::size_t elements = arena_bytes / sizeof(T);
  T* data() { return reinterpret_cast<T*>(bytes); }

  template <class U>
  std::span<U> span_of(const placed& p) {
    return p.null ? std::span<U>(static_cast<U*>(nullptr), p.count) : std::span<U>(data() + p.offset, p.count);
  }
};

bool overlap(const placed& x, const placed& y) {
  return !x.null && !y.null && x.count && y.count && x.offset < y.offset + y.count && y.offset < x.offset + x.count;
}

// A span of the call: where it starts and how long it is. Sizes usually agree (so that the call can
// be valid); a mode byte makes them disagree or a pointer null.
template <class T>
placed decode_span(byte_reader& in, std::size_t common) {
  placed p{};
  const std::uint8_t mode = in.u8();
  p.count = mode % 8 == 0 ? in.u8() % 48 : common;
  p.offset = in.u16() % arena<T>::elements;
  p.count = std::min(p.count, arena<T>::elements - p.offset);  // every span lies in the arena
  p.null = mode % 16 == 1;
  return p;
}

simd_target decode_target(std::uint8_t b) {
  const simd_target all[] = {simd_target::automatic, simd_target::scalar, simd_target::sse2, simd_target::avx2,
                             simd_target::avx512};
  return all[b % 5];
}

void expect_message(const std::invalid_argument& e, const char* function) {
  const std::string what = e.what();
  if (what.find("gimbal::") == std::string::npos)
    gimbal::fuzz::fail("std::invalid_argument without the gimbal:: function name");
  if (std::string_view(function) != "target" && what.find(function) == std::string::npos &&
      what.find("exec::target") == std::string::npos)
    gimbal::fuzz::fail("std::invalid_argument message names neither the function nor the option");
}

// Runs `call`; checks that it throws exactly when `valid` is false, and that nothing but the byte
// ranges in `outputs` changed.
template <class T, class Call>
void run_checked(arena<T>& mem, bool valid, const std::vector<placed>& outputs, const char* function, const Call& call) {
  std::uint8_t before[arena_bytes];
  std::memcpy(before, mem.bytes, arena_bytes);
  bool threw = false;
  try {
    call();
  } catch (const std::invalid_argument& e) {
    threw = true;
    expect_message(e, function);
  }
  if (threw && valid) gimbal::fuzz::fail("valid arguments were rejected");
  if (!threw && !valid) gimbal::fuzz::fail("invalid arguments were accepted");
  for (std::size_t byte = 0; byte < arena_bytes; ++byte) {
    if (before[byte] == mem.bytes[byte]) continue;
    const std::size_t element = byte / sizeof(T);
    const bool in_output = !threw && std::any_of(outputs.begin(), outputs.end(), [&](const placed& o) {
      return !o.null && element >= o.offset && element < o.offset + o.count;
    });
    if (!in_output) gimbal::fuzz::fail(threw ? "a rejected call wrote to memory" : "a call wrote outside its outputs");
  }
}

template <class T>
bool finite_or_nan_ok(T got, double ref, bool finite, double bound) {
  return finite ? std::fabs(static_cast<double>(got) - ref) <= bound : std::isnan(got);
}

template <class T>
void fuzz_matrix(byte_reader& in, arena<T>& mem) {
  const convention& conv = convention::all()[in.u8() % 24];
  const simd_target target = decode_target(in.u8());
  const std::size_t n = in.u8() % 40;
  std::vector<placed> spans;
  for (int s = 0; s < 12; ++s) spans.push_back(decode_span<T>(in, n));
  // Inputs may overlap each other; outputs may overlap nothing.
  bool valid = target_supported(target);
  for (const placed& s : spans) valid = valid && s.count == spans[0].count && !(s.null && s.count);
  for (int o = 3; o < 12; ++o)
    for (int other = 0; other < o; ++other) valid = valid && !overlap(spans[o], spans[other]);
  const std::vector<placed> outputs(spans.begin() + 3, spans.end());
  // The inputs as they are before the call (a valid call cannot change them: they do not overlap outputs).
  std::vector<T> a, b, c;
  for (std::size_t i = 0; !spans[0].null && i < spans[0].count; ++i) a.push_back(mem.data()[spans[0].offset + i]);
  for (std::size_t i = 0; !spans[1].null && i < spans[1].count; ++i) b.push_back(mem.data()[spans[1].offset + i]);
  for (std::size_t i = 0; !spans[2].null && i < spans[2].count; ++i) c.push_back(mem.data()[spans[2].offset + i]);
  matrix_planes<T> out;
  for (int e = 0; e < 9; ++e) out[e] = mem.template span_of<T>(spans[3 + e]);
  run_checked(mem, valid, outputs, "euler_to_matrix", [&] {
    euler_to_matrix<T>(conv, mem.template span_of<const T>(spans[0]), mem.template span_of<const T>(spans[1]),
                       mem.template span_of<const T>(spans[2]), out, exec{.threads = 1, .target = target});
  });
  if (!valid) return;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const reference::matrix3 ref = reference::euler_to_matrix(conv, a[i], b[i], c[i]);
    const bool finite = std::isfinite(a[i]) && std::isfinite(b[i]) && std::isfinite(c[i]);
    for (int e = 0; e < 9; ++e)
      if (!finite_or_nan_ok(out[e][i], ref[e], finite, sizeof(T) == 4 ? 1e-6 : 1e-14))
        gimbal::fuzz::fail("a valid call in the arena got a wrong matrix");
  }
}

template <class T>
void fuzz_sincos(byte_reader& in, arena<T>& mem) {
  const simd_target target = decode_target(in.u8());
  const std::size_t n = in.u8() % 40;
  std::vector<placed> spans;
  for (int s = 0; s < 3; ++s) spans.push_back(decode_span<T>(in, n));
  bool valid = target_supported(target);
  for (const placed& s : spans) valid = valid && s.count == spans[0].count && !(s.null && s.count);
  valid = valid && !overlap(spans[1], spans[0]) && !overlap(spans[2], spans[0]) && !overlap(spans[2], spans[1]);
  std::vector<T> x;
  for (std::size_t i = 0; !spans[0].null && i < spans[0].count; ++i) x.push_back(mem.data()[spans[0].offset + i]);
  const std::span<T> s = mem.template span_of<T>(spans[1]), c = mem.template span_of<T>(spans[2]);
  run_checked(mem, valid, {spans[1], spans[2]}, "sincos", [&] {
    sincos<T>(mem.template span_of<const T>(spans[0]), s, c, exec{.threads = 1, .target = target});
  });
  if (!valid) return;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const bool finite = std::isfinite(x[i]);
    // Loose here (the ulp bound is fuzz_sincos's job): this checks the right element went to the right place.
    if (!finite_or_nan_ok(s[i], std::sin(static_cast<double>(x[i])), finite, 1e-5) ||
        !finite_or_nan_ok(c[i], std::cos(static_cast<double>(x[i])), finite, 1e-5))
      gimbal::fuzz::fail("a valid sincos call in the arena got a wrong result");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  byte_reader in(data, size);
  const std::uint8_t what = in.u8();
  const std::uint64_t seed = in.seed();
  // The arena's contents: arbitrary values (NaN and Inf included) from the input's hash.
  auto fill = [&](auto& mem) {
    gimbal::fuzz::filler f{seed};
    for (std::size_t i = 0; i < arena_bytes; i += 8) {
      const std::uint64_t r = f.next();
      std::memcpy(mem.bytes + i, &r, 8);
    }
  };
  switch (what % 4) {
    case 0: { arena<float> mem; fill(mem); fuzz_matrix<float>(in, mem); break; }
    case 1: { arena<double> mem; fill(mem); fuzz_matrix<double>(in, mem); break; }
    case 2: { arena<float> mem; fill(mem); fuzz_sincos<float>(in, mem); break; }
    default: { arena<double> mem; fill(mem); fuzz_sincos<double>(in, mem); break; }
  }
  return 0;
}
