#include "validate.hpp"

#include <stdexcept>

namespace gimbal::detail {

void fail(const char* function, const std::string& what) {
  throw std::invalid_argument(std::string("gimbal::") + function + ": " + what);
}

void fail_count(const char* function, const arg& x, std::size_t n, const char* reference) {
  fail(function, std::string(x.name) + " has " + std::to_string(x.count) + " elements but " + reference + " has " +
                     std::to_string(n));
}

void fail_data(const char* function, const arg& x) {
  fail(function, std::string(x.name) + " has a null data pointer and " + std::to_string(x.count) + " elements");
}

void fail_overlap(const char* function, const arg& out, const arg& other) {
  fail(function, std::string("output ") + out.name + " overlaps " + other.name + " (" + std::to_string(out.count) +
                     " and " + std::to_string(other.count) + " elements)");
}

void fail_partial_overlap(const char* function, const arg& out, const arg& in) {
  fail(function, std::string("output ") + out.name + " partially overlaps " + in.name +
                     " (only exact in-place is allowed)");
}

}  // namespace gimbal::detail
