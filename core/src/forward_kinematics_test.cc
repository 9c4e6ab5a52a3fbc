#include "opticap/core/forward_kinematics.h"

#include <random>

#include <gtest/gtest.h>

#include "opticap/core/error.h"

namespace opticap::core {
namespace {

// pelvis → spine → head, pelvis → hip → knee (a small tree, parents first).
Joint MakeJoint(std::string name, int parent, const Eigen::Vector3d& offset, JointType type = JointType::kBall) {
  Joint joint;
  joint.name = std::move(name);
  joint.parent = parent;
  joint.offset_in_parent = offset;
  joint.type = type;
  return joint;
}

Skeleton MakeSkeleton() {
  return Skeleton({MakeJoint("pelvis", -1, {0, 0, 1.0}, JointType::kFreeRoot),
                   MakeJoint("spine", 0, {0, 0, 0.3}),
                   MakeJoint("head", 1, {0, 0.05, 0.4}),
                   MakeJoint("hip", 0, {0.1, 0, -0.05}),
                   MakeJoint("knee", 3, {0, 0, -0.45}, JointType::kHinge)});
}

Eigen::Quaterniond Rotation(double angle, const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis.normalized()));
}

TEST(ForwardKinematics, ReferencePoseAddsOffsets) {
  const Skeleton skeleton = MakeSkeleton();
  const WorldPose world = ForwardKinematics(skeleton, Pose::Reference(skeleton));
  EXPECT_LT((world.joint_in_world[2] - Eigen::Vector3d(0, 0.05, 1.7)).norm(), 1e-15);
  EXPECT_LT((world.joint_in_world[4] - Eigen::Vector3d(0.1, 0, 0.5)).norm(), 1e-15);
}

TEST(ForwardKinematics, ParentRotationMovesChildren) {
  const Skeleton skeleton = MakeSkeleton();
  Pose pose = Pose::Reference(skeleton);
  // Hip bent 90° about x: the knee, 0.45 m below the hip, swings to +y.
  pose.local_rotations[3] = Rotation(M_PI / 2, Eigen::Vector3d::UnitX());
  const WorldPose world = ForwardKinematics(skeleton, pose);
  EXPECT_LT((world.joint_in_world[4] - Eigen::Vector3d(0.1, 0.45, 0.95)).norm(), 1e-12);
  // Q_knee = Q_hip · R_knee
  EXPECT_LT(world.world_from_joint[4].angularDistance(pose.local_rotations[3]), 1e-12);
}

TEST(ForwardKinematics, LocalPoseFromWorldInvertsIt) {
  const Skeleton skeleton = MakeSkeleton();
  std::mt19937 random(11);
  std::normal_distribution<double> n(0.0, 1.0);
  Pose pose = Pose::Reference(skeleton);
  pose.local_translations[0] = {0.3, -0.2, 0.95};
  for (auto& rotation : pose.local_rotations) {
    rotation = Rotation(n(random), Eigen::Vector3d(n(random), n(random), n(random)));
  }
  const Pose recovered = LocalPoseFromWorld(skeleton, ForwardKinematics(skeleton, pose));
  for (int i = 0; i < skeleton.JointCount(); ++i) {
    EXPECT_LT(recovered.local_rotations[i].angularDistance(pose.local_rotations[i]), 1e-12) << i;
    EXPECT_LT((recovered.local_translations[i] - pose.local_translations[i]).norm(), 1e-12) << i;
  }
}

TEST(ForwardKinematics, RejectsPoseOfTheWrongSize) {
  const Skeleton skeleton = MakeSkeleton();
  Pose pose = Pose::Reference(skeleton);
  pose.local_rotations.pop_back();
  EXPECT_THROW(ForwardKinematics(skeleton, pose), Error);
}

}  // namespace
}  // namespace opticap::core
