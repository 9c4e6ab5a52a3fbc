#include "opticap/core/shortest_arc.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace opticap::core {
namespace {

TEST(ShortestArc, TurnsFromOntoToAboutTheirCrossProduct) {
  const Eigen::Vector3d from(2.0, 0.0, 0.0);
  const Eigen::Vector3d to(0.0, 0.5, 0.5);
  const Eigen::Quaterniond rotation = ShortestArcRotation(from, to);
  EXPECT_NEAR(rotation.norm(), 1.0, 1e-14);
  EXPECT_LT((rotation * from.normalized() - to.normalized()).norm(), 1e-14);
  const Eigen::AngleAxisd angle_axis(rotation);
  EXPECT_NEAR(angle_axis.angle(), std::numbers::pi / 2.0, 1e-14);
  EXPECT_LT((angle_axis.axis() - from.cross(to).normalized()).norm(), 1e-14);
}

TEST(ShortestArc, IsIdentityForOneDirection) {
  const Eigen::Quaterniond rotation = ShortestArcRotation(Eigen::Vector3d(0.0, 3.0, 4.0), Eigen::Vector3d(0.0, 0.6, 0.8));
  EXPECT_LT(rotation.angularDistance(Eigen::Quaterniond::Identity()), 1e-7);
}

TEST(ShortestArc, HalfTurnsForOppositeDirections) {
  const Eigen::Vector3d from(0.3, -1.0, 0.2);
  const Eigen::Quaterniond rotation = ShortestArcRotation(from, -from);
  EXPECT_LT((rotation * from + from).norm(), 1e-12);
  const Eigen::AngleAxisd angle_axis(rotation);
  EXPECT_NEAR(angle_axis.angle(), std::numbers::pi, 1e-12);
  EXPECT_NEAR(angle_axis.axis().dot(from), 0.0, 1e-12);
}

}  // namespace
}  // namespace opticap::core
