#include "opticap/synthetic/joint_angles.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "opticap/core/error.h"
#include "opticap/core/euler.h"

namespace opticap::synthetic {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

core::Joint MakeJoint(core::JointType type, Eigen::Vector3d axis_a = Eigen::Vector3d::UnitX(),
                      Eigen::Vector3d axis_b = Eigen::Vector3d::UnitY()) {
  return core::Joint{.name = "j", .type = type, .axis_a = axis_a, .axis_b = axis_b, .limits = {}};
}

TEST(JointAngles, BallJointsUseTheirLimitsOrder) {
  for (const core::EulerOrder order : {core::EulerOrder::kXYZ, core::EulerOrder::kZXY, core::EulerOrder::kYZX}) {
    core::Joint joint = MakeJoint(core::JointType::kBall);
    joint.limits.order = order;
    const Eigen::Vector3d angles(40 * kDeg, -25 * kDeg, 70 * kDeg);
    const Eigen::Quaterniond rotation = RotationFromJointAngles(joint, angles);
    EXPECT_TRUE(rotation.isApprox(core::QuaternionFromEuler(order, angles), 1e-14));
    EXPECT_TRUE(JointAnglesFromRotation(joint, rotation).isApprox(angles, 1e-12));
    EXPECT_NEAR(JointTypeResidual(joint, rotation), 0.0, 1e-12);
  }
}

TEST(JointAngles, HingeAngleIsAboutItsAxisWithItsSign) {
  const core::Joint joint = MakeJoint(core::JointType::kHinge, -Eigen::Vector3d::UnitZ());
  const Eigen::Quaterniond rotation(Eigen::AngleAxisd(-30 * kDeg, Eigen::Vector3d::UnitZ()));
  EXPECT_NEAR(JointAnglesFromRotation(joint, rotation)[0], 30 * kDeg, 1e-12);
  EXPECT_TRUE(RotationFromJointAngles(joint, {30 * kDeg, 0, 0}).isApprox(rotation, 1e-14));
  EXPECT_NEAR(JointTypeResidual(joint, rotation), 0.0, 1e-12);

  // A rotation off the axis: the twist about it remains, the rest is residual.
  const Eigen::Quaterniond off = rotation * Eigen::AngleAxisd(10 * kDeg, Eigen::Vector3d::UnitX());
  EXPECT_NEAR(JointTypeResidual(joint, off), 10 * kDeg, 1e-3);
}

TEST(JointAngles, UniversalJointTurnsAboutAxisAThenAxisB) {
  const core::Joint joint = MakeJoint(core::JointType::kUniversal, -Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitZ());
  const Eigen::Quaterniond rotation = Eigen::AngleAxisd(50 * kDeg, -Eigen::Vector3d::UnitY()) *
                                      Eigen::AngleAxisd(-15 * kDeg, -Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d angles = JointAnglesFromRotation(joint, rotation);
  EXPECT_NEAR(angles[0], 50 * kDeg, 1e-12);
  EXPECT_NEAR(angles[1], -15 * kDeg, 1e-12);
  EXPECT_EQ(angles[2], 0.0);
  EXPECT_TRUE(RotationFromJointAngles(joint, angles).isApprox(rotation, 1e-14));
  EXPECT_NEAR(JointTypeResidual(joint, rotation), 0.0, 1e-12);

  // A twist about the third axis is no universal joint's movement.
  const Eigen::Quaterniond twisted = rotation * Eigen::AngleAxisd(8 * kDeg, Eigen::Vector3d::UnitX());
  EXPECT_GT(JointTypeResidual(joint, twisted), 7 * kDeg);
}

TEST(JointAngles, FixedJointsHaveNoAngles) {
  const core::Joint joint = MakeJoint(core::JointType::kFixed);
  const Eigen::Quaterniond rotation(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
  EXPECT_EQ(JointAnglesFromRotation(joint, rotation), Eigen::Vector3d::Zero());
  EXPECT_NEAR(JointTypeResidual(joint, rotation), 0.3, 1e-12);
  EXPECT_EQ(JointAngleCount(core::JointType::kFixed), 0);
  EXPECT_EQ(JointAngleCount(core::JointType::kUniversal), 2);
}

TEST(JointAngles, LimitsCompareTheComponentsTheTypeUses) {
  core::Joint hinge = MakeJoint(core::JointType::kHinge);
  hinge.limits.enabled = true;
  hinge.limits.min_rad = Eigen::Vector3d(0.0, 0.0, 0.0);
  hinge.limits.max_rad = Eigen::Vector3d(1.0, 0.0, 0.0);
  EXPECT_TRUE(WithinJointLimits(hinge, {0.5, 3.0, -3.0}));
  EXPECT_FALSE(WithinJointLimits(hinge, {1.1, 0.0, 0.0}));
  EXPECT_FALSE(WithinJointLimits(hinge, {-0.01, 0.0, 0.0}));
  EXPECT_TRUE(WithinJointLimits(hinge, {-0.01, 0.0, 0.0}, 0.02));
  hinge.limits.enabled = false;
  EXPECT_TRUE(WithinJointLimits(hinge, {5.0, 0.0, 0.0}));
}

TEST(JointAngles, ParallelUniversalAxesAreAnError) {
  const core::Joint joint = MakeJoint(core::JointType::kUniversal, Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX());
  EXPECT_THROW(JointAnglesFromRotation(joint, Eigen::Quaterniond::Identity()), core::Error);
  EXPECT_THROW(RotationFromJointAngles(MakeJoint(core::JointType::kHinge, Eigen::Vector3d::Zero()), {0.1, 0, 0}),
               core::Error);
}

}  // namespace
}  // namespace opticap::synthetic
