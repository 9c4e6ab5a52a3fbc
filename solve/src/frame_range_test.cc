#include "opticap/solve/frame_range.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "opticap/core/error.h"

namespace opticap::solve {
namespace {

TEST(FrameRangeTest, FramesComeInTakeOrderEachOnce) {
  EXPECT_EQ(FramesOfRanges({{5, 7}, {0, 0}, {6, 8}}, 10, "test"), (std::vector<int>{0, 5, 6, 7, 8}));
  EXPECT_EQ(FramesOfRanges({{0, 9}}, 10, "test").size(), 10u);
}

TEST(FrameRangeTest, EmptyOrOutsideRangesAreErrorsNamingThem) {
  EXPECT_THROW(FramesOfRanges({}, 10, "test"), core::Error);
  for (const FrameRange& range : {FrameRange{-1, 3}, FrameRange{3, 10}, FrameRange{4, 3}}) {
    try {
      FramesOfRanges({{0, 0}, range}, 10, "calibration");
      ADD_FAILURE() << range.first << ":" << range.last << " accepted";
    } catch (const core::Error& error) {
      const std::string expected = "calibration: frames " + std::to_string(range.first) + " to " +
                                   std::to_string(range.last) + " are not within the take's 10";
      EXPECT_EQ(error.what(), expected);
    }
  }
}

}  // namespace
}  // namespace opticap::solve
