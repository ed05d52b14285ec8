#include "gimbal/convention.hpp"

#include <stdexcept>

namespace gimbal {

namespace {

constexpr convention make(const char (&s)[4]) {
  const bool upper = s[0] <= 'Z';
  auto ax = [](char ch) { return static_cast<axis>((ch | 0x20) - 'x'); };
  return convention(ax(s[0]), ax(s[1]), ax(s[2]), upper ? frame::intrinsic : frame::extrinsic);
}

constexpr std::array<convention, 24> all_conventions = {
    make("XYZ"), make("XZY"), make("YXZ"), make("YZX"), make("ZXY"), make("ZYX"),
    make("XYX"), make("XZX"), make("YXY"), make("YZY"), make("ZXZ"), make("ZYZ"),
    make("xyz"), make("xzy"), make("yxz"), make("yzx"), make("zxy"), make("zyx"),
    make("xyx"), make("xzx"), make("yxy"), make("yzy"), make("zxz"), make("zyz")};

[[noreturn]] void throw_bad(std::string_view text, const char* why) {
  throw std::invalid_argument("gimbal::convention: \"" + std::string(text) + "\" is not a convention (" + why +
                              "); expected three axis letters, all upper case for intrinsic (rotating axes) or all "
                              "lower case for extrinsic (fixed axes), no two adjacent letters equal: "
                              "XYZ XZY YXZ YZX ZXY ZYX XYX XZX YXY YZY ZXZ ZYZ, or the same in lower case");
}

}  // namespace

void convention::throw_repeated_axis() {
  throw std::invalid_argument("gimbal::convention: two adjacent axes are equal");
}

convention convention::parse(std::string_view text) {
  if (text.size() != 3) throw_bad(text, "it must be 3 letters long");
  bool upper = false, lower = false;
  std::array<axis, 3> ax{};
  for (std::size_t k = 0; k < 3; ++k) {
    const char ch = text[k];
    if (ch >= 'X' && ch <= 'Z') {
      upper = true;
      ax[k] = static_cast<axis>(ch - 'X');
    } else if (ch >= 'x' && ch <= 'z') {
      lower = true;
      ax[k] = static_cast<axis>(ch - 'x');
    } else {
      throw_bad(text, "letters must be x, y or z");
    }
  }
  if (upper && lower) throw_bad(text, "mixed case: upper is intrinsic, lower is extrinsic");
  if (ax[0] == ax[1] || ax[1] == ax[2]) throw_bad(text, "two adjacent axes are equal");
  return convention(ax[0], ax[1], ax[2], upper ? frame::intrinsic : frame::extrinsic);
}

std::span<const convention, 24> convention::all() noexcept { return all_conventions; }

std::string convention::name() const {
  std::string s(3, ' ');
  const char base = intrinsic() ? 'X' : 'x';
  for (std::size_t k = 0; k < 3; ++k) s[k] = static_cast<char>(base + static_cast<int>(axes_[k]));
  return s;
}

}  // namespace gimbal
