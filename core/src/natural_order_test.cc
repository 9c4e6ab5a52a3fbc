#include "opticap/core/natural_order.h"

#include <algorithm>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace opticap::core {
namespace {

TEST(NaturalLessTest, ComparesDigitRunsByValue) {
  EXPECT_TRUE(NaturalLess("cam_2", "cam_10"));
  EXPECT_FALSE(NaturalLess("cam_10", "cam_2"));
  EXPECT_TRUE(NaturalLess("left9", "left10"));
  EXPECT_TRUE(NaturalLess("a", "b"));
  EXPECT_TRUE(NaturalLess("cam", "cam1"));
}

TEST(NaturalLessTest, IsATotalOrderOverLeadingZeros) {
  // "cam02" and "cam2" are equal by value; the plain comparison orders them.
  EXPECT_NE(NaturalLess("cam02", "cam2"), NaturalLess("cam2", "cam02"));
  EXPECT_FALSE(NaturalLess("cam2", "cam2"));
  std::vector<std::string> names = {"cam10", "cam02", "cam1", "cam2", "cam001"};
  std::sort(names.begin(), names.end(), [](const std::string& a, const std::string& b) { return NaturalLess(a, b); });
  EXPECT_EQ(names, (std::vector<std::string>{"cam001", "cam1", "cam02", "cam2", "cam10"}));
}

}  // namespace
}  // namespace opticap::core
