#include "opticap/core/euler.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace opticap::core {
namespace {

constexpr EulerOrder kOrders[] = {EulerOrder::kXYZ, EulerOrder::kXZY, EulerOrder::kYXZ,
                                  EulerOrder::kYZX, EulerOrder::kZXY, EulerOrder::kZYX};

Eigen::Matrix3d AxisRotation(int axis, double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}

TEST(Euler, ComposesInListedOrder) {
  // ZXY: R = Rz(a) Rx(b) Ry(c).
  const Eigen::Vector3d angles(0.3, -0.8, 1.2);
  const Eigen::Matrix3d expected = AxisRotation(2, 0.3) * AxisRotation(0, -0.8) * AxisRotation(1, 1.2);
  const Eigen::Matrix3d actual = QuaternionFromEuler(EulerOrder::kZXY, angles).toRotationMatrix();
  EXPECT_LT((actual - expected).norm(), 1e-14);
}

TEST(Euler, DecompositionInvertsCompositionForEveryOrder) {
  std::mt19937 random(3);
  std::uniform_real_distribution<double> outer(-3.1, 3.1), middle(-1.55, 1.55);
  for (const EulerOrder order : kOrders) {
    for (int i = 0; i < 500; ++i) {
      const Eigen::Vector3d angles(outer(random), middle(random), outer(random));
      const Eigen::Vector3d recovered = EulerFromQuaternion(order, QuaternionFromEuler(order, angles));
      ASSERT_LT((recovered - angles).norm(), 1e-9) << ToString(order) << " " << angles.transpose();
    }
  }
}

TEST(Euler, GimbalLockStillReproducesTheRotation) {
  for (const EulerOrder order : kOrders) {
    for (const double beta : {M_PI / 2, -M_PI / 2}) {
      const Eigen::Quaterniond q = QuaternionFromEuler(order, {0.4, beta, -0.9});
      const Eigen::Vector3d angles = EulerFromQuaternion(order, q);
      const Eigen::Quaterniond back = QuaternionFromEuler(order, angles);
      EXPECT_LT(back.angularDistance(q), 1e-6) << ToString(order);
    }
  }
}

TEST(Euler, ParsesOrderNames) {
  EXPECT_EQ(ParseEulerOrder("zxy"), EulerOrder::kZXY);
  EXPECT_EQ(ParseEulerOrder("XYZ"), EulerOrder::kXYZ);
  EXPECT_FALSE(ParseEulerOrder("XXY").has_value());
  EXPECT_FALSE(ParseEulerOrder("").has_value());
  for (const EulerOrder order : kOrders) EXPECT_EQ(ParseEulerOrder(ToString(order)), order);
}

}  // namespace
}  // namespace opticap::core
