#include "opticap/synthetic/lframe.h"

#include <algorithm>
#include <set>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "opticap/core/error.h"

namespace opticap::synthetic {
namespace {

Eigen::Vector3d Marker(const LFrame& lframe, const std::string& name) {
  const auto it = std::find(lframe.marker_names.begin(), lframe.marker_names.end(), name);
  EXPECT_NE(it, lframe.marker_names.end()) << name;
  if (it == lframe.marker_names.end()) return Eigen::Vector3d::Constant(std::nan(""));
  return lframe.p_in_world[static_cast<std::size_t>(it - lframe.marker_names.begin())];
}

TEST(LFrameTest, MarkersGiveTheWorldAxesBack) {
  for (int count : {3, 4}) {
    const LFrame lframe = MakeLFrame(count);
    ASSERT_EQ(lframe.marker_names.size(), static_cast<std::size_t>(count));
    ASSERT_EQ(lframe.p_in_world.size(), static_cast<std::size_t>(count));
    // As a floor calibration would: origin at the corner marker, moved down
    // by the marker radius; x towards the long arm's end; y from the short
    // arm, made orthogonal; z = x × y.
    const Eigen::Vector3d origin = Marker(lframe, "lframe_origin") - Eigen::Vector3d(0, 0, kLFrameMarkerRadius_m);
    const Eigen::Vector3d x = (Marker(lframe, "lframe_x") - Marker(lframe, "lframe_origin")).normalized();
    Eigen::Vector3d y = Marker(lframe, "lframe_y") - Marker(lframe, "lframe_origin");
    y = (y - y.dot(x) * x).normalized();
    const Eigen::Vector3d z = x.cross(y);
    EXPECT_LT(origin.norm(), 1e-15);
    EXPECT_LT((x - Eigen::Vector3d::UnitX()).norm(), 1e-15);
    EXPECT_LT((y - Eigen::Vector3d::UnitY()).norm(), 1e-15);
    EXPECT_LT((z - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
    for (const Eigen::Vector3d& p : lframe.p_in_world) EXPECT_DOUBLE_EQ(p.z(), kLFrameMarkerRadius_m);
    if (count == 4) {
      const Eigen::Vector3d mid = Marker(lframe, "lframe_x_mid");
      EXPECT_LT((mid - Marker(lframe, "lframe_origin")).cross(x).norm(), 1e-15);  // on the x arm
    }
  }
}

TEST(LFrameTest, MarkersAreTellableApartByDistances) {
  // The arms differ, and the middle marker is off the long arm's middle, so
  // every pair of markers is a distinct distance.
  const LFrame lframe = MakeLFrame(4);
  std::set<long> distances_mm;
  for (std::size_t i = 0; i < lframe.p_in_world.size(); ++i) {
    for (std::size_t j = i + 1; j < lframe.p_in_world.size(); ++j) {
      distances_mm.insert(std::lround(1000.0 * (lframe.p_in_world[i] - lframe.p_in_world[j]).norm()));
    }
  }
  EXPECT_EQ(distances_mm.size(), 6u);
}

TEST(LFrameTest, OtherCountsAreRejected) {
  EXPECT_THROW(MakeLFrame(2), core::Error);
  EXPECT_THROW(MakeLFrame(5), core::Error);
}

}  // namespace
}  // namespace opticap::synthetic
