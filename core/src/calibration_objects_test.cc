#include "opticap/core/calibration_objects.h"

#include <gtest/gtest.h>

#include "opticap/core/error.h"

namespace opticap::core {
namespace {

CalibrationWand Wand3() { return {{"wand1", "wand2", "wand3"}, {0.0, 0.12, 0.50}}; }

CalibrationLFrame LFrame4() {
  return {{"lframe_origin", "lframe_x_mid", "lframe_x", "lframe_y"},
          {{0, 0, 0.007}, {0.15, 0, 0.007}, {0.40, 0, 0.007}, {0, 0.30, 0.007}}};
}

TEST(CalibrationWandTest, AcceptsAWandAndGivesItsLength) {
  const CalibrationWand wand = Wand3();
  EXPECT_NO_THROW(wand.Check());
  EXPECT_DOUBLE_EQ(wand.Length_m(), 0.50);
  EXPECT_EQ(wand.MarkerCount(), 3);
}

TEST(CalibrationWandTest, RefusesBadWands) {
  CalibrationWand two = Wand3();
  two.positions_m.pop_back();
  two.marker_names.pop_back();
  EXPECT_THROW(two.Check(), Error);
  CalibrationWand unordered = Wand3();
  unordered.positions_m = {0.0, 0.5, 0.12};
  EXPECT_THROW(unordered.Check(), Error);
  CalibrationWand shifted = Wand3();
  shifted.positions_m = {0.01, 0.12, 0.5};
  EXPECT_THROW(shifted.Check(), Error);
  CalibrationWand repeated = Wand3();
  repeated.marker_names[2] = "wand1";
  EXPECT_THROW(repeated.Check(), Error);
  CalibrationWand loose = Wand3();
  loose.ratio_tolerance = 0.0;
  EXPECT_THROW(loose.Check(), Error);
}

TEST(CalibrationLFrameTest, AcceptsAnLFrame) { EXPECT_NO_THROW(LFrame4().Check()); }

TEST(CalibrationLFrameTest, RefusesCollinearOrCrowdedMarkers) {
  CalibrationLFrame line = LFrame4();
  line.p_in_lframe[3] = {0.30, 0, 0.007};
  EXPECT_THROW(line.Check(), Error);
  CalibrationLFrame crowded = LFrame4();
  crowded.p_in_lframe[1] = {0.005, 0, 0.007};
  EXPECT_THROW(crowded.Check(), Error);
  CalibrationLFrame unnamed = LFrame4();
  unnamed.marker_names.pop_back();
  EXPECT_THROW(unnamed.Check(), Error);
}

}  // namespace
}  // namespace opticap::core
