// Internal: argument checks shared by every entry point. All of them run before anything is
// written and throw std::invalid_argument with a message naming the function, the argument and the
// sizes involved.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace gimbal::detail {

// A span as a named byte range, type-erased.
struct arg {
  const char* name;
  const void* data;
  std::size_t count;      // elements
  std::size_t elem_size;  // bytes per element

  template <class T>
  arg(const char* n, std::span<T> s) : name(n), data(s.data()), count(s.size()), elem_size(sizeof(T)) {}
  arg(const char* n, const void* d, std::size_t count_, std::size_t elem) : name(n), data(d), count(count_), elem_size(elem) {}
  std::uintptr_t begin() const noexcept { return reinterpret_cast<std::uintptr_t>(data); }
  std::uintptr_t end() const noexcept { return begin() + count * elem_size; }
};

[[noreturn]] void fail(const char* function, const std::string& what);

// `x` must have exactly `n` elements (`reference` names what n comes from, e.g. "a").
void require_count(const char* function, const arg& x, std::size_t n, const char* reference);
// A non-empty span must not have a null data pointer.
void require_data(const char* function, const arg& x);
// The byte ranges of `out` and `other` must not overlap at all.
void require_disjoint(const char* function, const arg& out, const arg& other);
// The byte ranges must either be identical (in place) or not overlap.
void require_same_or_disjoint(const char* function, const arg& out, const arg& in);

}  // namespace gimbal::detail
