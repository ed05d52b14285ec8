#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <string>

#include "gimbal/convention.hpp"

namespace gimbal {
namespace {

TEST(Convention, ParsesAll24AndNamesThemBack) {
  std::set<std::string> seen;
  for (const convention& c : convention::all()) {
    const std::string name = c.name();
    EXPECT_EQ(convention::parse(name), c) << name;
    EXPECT_EQ(c.intrinsic(), name[0] <= 'Z') << name;
    EXPECT_EQ(c.proper_euler(), name[0] == name[2]) << name;
    seen.insert(name);
  }
  EXPECT_EQ(seen.size(), 24u);
}

TEST(Convention, YawPitchRollIsIntrinsicZYX) {
  EXPECT_EQ(yaw_pitch_roll, convention::parse("ZYX"));
  EXPECT_EQ(yaw_pitch_roll.name(), "ZYX");
}

TEST(Convention, ExtrinsicEqualsReversedIntrinsic) {
  EXPECT_EQ(convention::parse("xyz").as_intrinsic(), convention::parse("ZYX"));
  EXPECT_EQ(convention::parse("zxz").as_intrinsic(), convention::parse("ZXZ"));
  EXPECT_EQ(convention::parse("XYZ").as_intrinsic(), convention::parse("XYZ"));
}

TEST(Convention, RejectsBadStringsNamingThem) {
  for (const char* bad : {"", "X", "XY", "XYZX", "XyZ", "xYz", "XXY", "XYY", "ZZZ", "xxz", "ABC", "XY1", " XYZ", "XYZ ",
                          "xy z", "zyx\n"}) {
    try {
      (void)convention::parse(bad);
      ADD_FAILURE() << "accepted \"" << bad << "\"";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("\"") + bad + "\""), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("XYZ XZY"), std::string::npos) << e.what();
    }
  }
}

TEST(Convention, ConstructorRejectsRepeatedAdjacentAxes) {
  EXPECT_THROW(convention(axis::x, axis::x, axis::y, frame::intrinsic), std::invalid_argument);
  EXPECT_THROW(convention(axis::x, axis::y, axis::y, frame::extrinsic), std::invalid_argument);
  EXPECT_NO_THROW(convention(axis::x, axis::y, axis::x, frame::extrinsic));
}

TEST(Convention, DegreeHelpers) {
  EXPECT_DOUBLE_EQ(radians(180.0), 3.141592653589793);
  EXPECT_DOUBLE_EQ(degrees(3.141592653589793), 180.0);
  EXPECT_FLOAT_EQ(radians(90.0f), 1.5707964f);
}

}  // namespace
}  // namespace gimbal
