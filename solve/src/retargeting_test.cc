#include "opticap/solve/retargeting.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "opticap/core/body_template.h"
#include "opticap/core/error.h"
#include "opticap/core/forward_kinematics.h"
#include "opticap/synthetic/procedural_motion.h"

namespace opticap::solve {
namespace {

// The cmu41 skeleton with its arms hanging down in the reference pose (an
// A-pose rig's rest), its legs 10 % longer, and "rig:" before every name.
core::Skeleton ArmsDownLongLegs(const core::Skeleton& a) {
  std::vector<core::Joint> joints = a.joints();
  const Eigen::Quaterniond left_down(Eigen::AngleAxisd(-M_PI / 2.0, Eigen::Vector3d::UnitY()));
  for (core::Joint& joint : joints) {
    const std::string& name = joint.name;
    const bool left_arm = name.rfind("LeftForeArm", 0) == 0 || name.rfind("LeftHand", 0) == 0;
    const bool right_arm = name.rfind("RightForeArm", 0) == 0 || name.rfind("RightHand", 0) == 0;
    if (left_arm) joint.offset_in_parent = left_down * joint.offset_in_parent;
    if (right_arm) joint.offset_in_parent = left_down.conjugate() * joint.offset_in_parent;
    if (name.find("Leg") != std::string::npos || name.find("Foot") != std::string::npos) {
      joint.offset_in_parent *= 1.1;
    }
    joint.name = "rig:" + name;
  }
  return core::Skeleton(joints);
}

JointMap PrefixMap(const core::Skeleton& a) {
  JointMap map;
  for (const core::Joint& joint : a.joints()) map.a_to_b.emplace_back(joint.name, "rig:" + joint.name);
  return map;
}

TEST(RetargetingTest, EveryBonePointsWhereTheSourcesDoes) {
  const core::BodyTemplate body = core::BuiltInBodyTemplate("cmu41");
  const core::Skeleton& a = body.skeleton;
  const core::Skeleton b = ArmsDownLongLegs(a);
  synthetic::ProceduralMotionOptions options;
  options.kind = synthetic::MotionKind::kRangeOfMotion;
  options.frame_count = 200;
  const core::Motion motion = synthetic::MakeProceduralMotion(body, options);
  const Retargeting retargeting = MakeRetargeting(a, b, PrefixMap(a));
  // The hips stand higher above the feet by the longer legs.
  EXPECT_GT(retargeting.root_scale, 1.08);
  EXPECT_LT(retargeting.root_scale, 1.1);
  const core::Motion on_b = Retarget(a, motion, b, retargeting);
  ASSERT_EQ(on_b.FrameCount(), motion.FrameCount());
  double worst_rad = 0.0;
  for (int frame = 0; frame < motion.FrameCount(); ++frame) {
    const core::WorldPose world_a = core::ForwardKinematics(a, motion.frames[frame]);
    const core::WorldPose world_b = core::ForwardKinematics(b, on_b.frames[frame]);
    for (int j = 1; j < b.JointCount(); ++j) {
      const int parent = b.joint(j).parent;
      const Eigen::Vector3d bone_a = world_a.joint_in_world[j] - world_a.joint_in_world[parent];
      const Eigen::Vector3d bone_b = world_b.joint_in_world[j] - world_b.joint_in_world[parent];
      if (bone_a.norm() < 1e-6) continue;
      worst_rad = std::max(worst_rad, std::acos(std::clamp(bone_a.normalized().dot(bone_b.normalized()), -1.0, 1.0)));
    }
  }
  EXPECT_LT(worst_rad, 1e-6);
  // In B's own reference pose the hanging arm is the identity; A's T-pose
  // (the identity on A) raises it: the shoulder's rotation on B is 90 degrees.
  const core::Motion t_pose = Retarget(a, core::Motion{120.0, {core::Pose::Reference(a)}}, b, retargeting);
  const int left_arm = b.FindJoint("rig:LeftArm");
  EXPECT_NEAR(Eigen::AngleAxisd(t_pose.frames[0].local_rotations[left_arm]).angle(), M_PI / 2.0, 1e-9);
}

TEST(RetargetingTest, TheSameSkeletonGivesTheSameMotion) {
  const core::BodyTemplate body = core::BuiltInBodyTemplate("cmu41");
  synthetic::ProceduralMotionOptions options;
  options.frame_count = 20;
  const core::Motion motion = synthetic::MakeProceduralMotion(body, options);
  const core::Motion same = Retarget(body.skeleton, motion, body.skeleton, MakeRetargeting(body.skeleton, body.skeleton));
  for (int frame = 0; frame < motion.FrameCount(); ++frame) {
    for (int j = 0; j < body.skeleton.JointCount(); ++j) {
      EXPECT_LT(motion.frames[frame].local_rotations[j].angularDistance(same.frames[frame].local_rotations[j]), 1e-12);
    }
    EXPECT_LT((motion.frames[frame].local_translations[0] - same.frames[frame].local_translations[0]).norm(), 1e-12);
  }
}

TEST(RetargetingTest, BadMapsAreErrors) {
  const core::Skeleton a = core::BuiltInBodyTemplate("cmu41").skeleton;
  const core::Skeleton b = ArmsDownLongLegs(a);
  EXPECT_THROW(MakeRetargeting(a, b, {{{"Hips", "rig:Nope"}}}), core::Error);
  EXPECT_THROW(MakeRetargeting(a, b, {{{"Nope", "rig:Hips"}}}), core::Error);
  EXPECT_THROW(MakeRetargeting(a, b, {{{"Hips", "rig:Hips"}, {"Spine", "rig:Hips"}}}), core::Error);
  EXPECT_THROW(MakeRetargeting(a, b, {{{"Spine", "rig:Spine"}}}), core::Error);  // roots unmapped
  EXPECT_THROW(MakeRetargeting(a, b), core::Error);  // no common names: roots unmapped
}

}  // namespace
}  // namespace opticap::solve
