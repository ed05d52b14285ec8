#include "validate.hpp"

#include <stdexcept>

namespace gimbal::detail {

namespace {
bool overlap(const arg& x, const arg& y) noexcept {
  return x.count != 0 && y.count != 0 && x.begin() < y.end() && y.begin() < x.end();
}
}  // namespace

void fail(const char* function, const std::string& what) {
  throw std::invalid_argument(std::string("gimbal::") + function + ": " + what);
}

void require_count(const char* function, const arg& x, std::size_t n, const char* reference) {
  if (x.count != n)
    fail(function, std::string(x.name) + " has " + std::to_string(x.count) + " elements but " + reference + " has " +
                       std::to_string(n));
}

void require_data(const char* function, const arg& x) {
  if (x.count != 0 && x.data == nullptr)
    fail(function, std::string(x.name) + " has a null data pointer and " + std::to_string(x.count) + " elements");
}

void require_disjoint(const char* function, const arg& out, const arg& other) {
  if (overlap(out, other))
    fail(function, std::string("output ") + out.name + " overlaps " + other.name + " (" + std::to_string(out.count) +
                       " and " + std::to_string(other.count) + " elements)");
}

void require_same_or_disjoint(const char* function, const arg& out, const arg& in) {
  if (out.begin() == in.begin() && out.count == in.count) return;
  if (overlap(out, in))
    fail(function, std::string("output ") + out.name + " partially overlaps " + in.name +
                       " (only exact in-place is allowed)");
}

}  // namespace gimbal::detail
