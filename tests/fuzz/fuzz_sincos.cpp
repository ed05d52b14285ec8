// Differential fuzzing of gimbal::sincos: arbitrary bytes become a type, a size, alignment offsets,
// a thread count and arguments (NaN, Inf, denormals, huge included). Every target this CPU runs is
// held to its ulp bound in include/gimbal/trig.hpp (tests/ulp.hpp) against a wider reference (double for float,
// long double for double), NaN for non-finite arguments, and the same bits for any thread count,
// alignment, position in the batch and neighbours.
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "fuzz_support.hpp"
#include "gimbal/gimbal.hpp"

namespace {

using namespace gimbal;
using gimbal::fuzz::byte_reader;

template <class T>
using wider = std::conditional_t<sizeof(T) == 4, double, long double>;

template <class T>
struct result {
  std::vector<T> sin, cos;
};

template <class T>
result<T> run(const std::vector<T>& x, const exec& options, std::size_t offset, std::size_t first = 0) {
  const std::size_t n = x.size() - first;
  std::vector<T> in(n + 16), s(n + 16, T(-7)), c(n + 16, T(-7));
  std::copy(x.begin() + first, x.end(), in.begin() + offset % 16);
  sincos<T>(std::span<const T>(in.data() + offset % 16, n), std::span<T>(s.data() + (offset / 16) % 16, n),
            std::span<T>(c.data() + (offset / 4) % 16, n), options);
  result<T> r;
  r.sin.assign(s.begin() + (offset / 16) % 16, s.begin() + (offset / 16) % 16 + n);
  r.cos.assign(c.begin() + (offset / 4) % 16, c.begin() + (offset / 4) % 16 + n);
  return r;
}

template <class T>
void check(const std::vector<T>& x, const result<T>& r, simd_target t) {
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) {
      if (!std::isnan(r.sin[i]) || !std::isnan(r.cos[i])) gimbal::fuzz::fail("non-finite argument without NaN results");
      continue;
    }
    using W = wider<T>;
    const W wx = static_cast<W>(x[i]);
    const double es = gimbal::ulp::error<T, W>(r.sin[i], std::sin(wx));
    const double ec = gimbal::ulp::error<T, W>(r.cos[i], std::cos(wx));
    const double bound = gimbal::ulp::sincos_bound(t);  // include/gimbal/trig.hpp, per target
    if (!(es <= bound) || !(ec <= bound)) {
      std::fprintf(stderr, "target %s x=%a sin=%a (%.2f ulp) cos=%a (%.2f ulp), bound %.1f ulp\n", target_name(t).data(),
                   static_cast<double>(x[i]), static_cast<double>(r.sin[i]), es, static_cast<double>(r.cos[i]), ec, bound);
      gimbal::fuzz::fail("sincos outside its documented ulp bound");
    }
  }
}

template <class T>
void require_same(const result<T>& x, const result<T>& y, std::size_t first, const char* what,
                  const std::vector<bool>* skip = nullptr) {
  for (std::size_t i = 0; i < y.sin.size(); ++i) {
    if (skip && (*skip)[i + first]) continue;
    if (!gimbal::fuzz::same_bits(x.sin[i + first], y.sin[i]) || !gimbal::fuzz::same_bits(x.cos[i + first], y.cos[i])) {
      std::fprintf(stderr, "element %zu differs\n", i + first);
      gimbal::fuzz::fail(what);
    }
  }
}

template <class T>
void fuzz_one(byte_reader& in) {
  const std::size_t n = gimbal::fuzz::decode_size(in);
  const std::size_t offset = in.u16(), other_offset = in.u16();
  const std::size_t threads = gimbal::fuzz::decode_threads(in.u8());
  const std::uint32_t poison_at = in.u32();
  const std::uint8_t poison_kind = in.u8();
  const std::vector<T> x = gimbal::fuzz::decode_values<T>(in, n, in.seed());
  for (simd_target t : gimbal::fuzz::targets_to_run()) {
    const result<T> serial = run(x, exec{.threads = 1, .target = t}, offset);
    check(x, serial, t);
    if (t == simd_target::scalar) continue;
    require_same(serial, run(x, exec{.threads = threads, .target = t}, other_offset), 0,
                 "thread count or alignment changed the result");
    if (n > 1) require_same(serial, run(x, exec{.threads = 1, .target = t}, 0, 1), 1, "position in the batch changed the result");
    if (n > 0) {
      std::vector<T> poisoned_x = x;
      std::vector<bool> poisoned(n, false);
      const std::size_t at = poison_at % n;
      const T values[] = {std::numeric_limits<T>::quiet_NaN(), std::numeric_limits<T>::infinity(),
                          -std::numeric_limits<T>::infinity(), std::numeric_limits<T>::max(), T(-3e38)};
      poisoned_x[at] = values[poison_kind % 5];
      poisoned[at] = true;
      const result<T> with_poison = run(poisoned_x, exec{.threads = 1, .target = t}, offset);
      require_same(serial, with_poison, 0, "a NaN/Inf/huge neighbour changed an element's result", &poisoned);
      check(poisoned_x, with_poison, t);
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
