#include "opticap/synthetic/subject_pose.h"

#include <numbers>

#include <gtest/gtest.h>

#include "opticap/core/error.h"
#include "opticap/synthetic/joint_angles.h"

namespace opticap::synthetic {
namespace {

// World position of a joint in the T-pose: the sum of the offsets up to it.
Eigen::Vector3d RestPosition(const core::Skeleton& skeleton, int joint) {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  for (int j = joint; j >= 0; j = skeleton.joint(j).parent) position += skeleton.joint(j).offset_in_parent;
  return position;
}

TEST(PoseSubject, TPosePutsMarkersWhereTheirOffsetsSay) {
  const Subject subject = MakeCmu41Subject();
  const PosedSubject posed = PoseSubject(subject, core::Pose::Reference(subject.skeleton));
  ASSERT_EQ(posed.world_from_joint.size(), static_cast<std::size_t>(subject.skeleton.JointCount()));
  for (int j = 0; j < subject.skeleton.JointCount(); ++j) {
    EXPECT_TRUE(posed.world_from_joint[j].rotation.isApprox(Eigen::Quaterniond::Identity(), 1e-15));
    EXPECT_TRUE(posed.world_from_joint[j].translation.isApprox(RestPosition(subject.skeleton, j), 1e-15));
  }
  ASSERT_EQ(posed.markers_in_world.size(), subject.marker_set.markers.size());
  for (std::size_t m = 0; m < subject.marker_set.markers.size(); ++m) {
    const core::MarkerAttachment& marker = subject.marker_set.markers[m];
    EXPECT_TRUE(posed.markers_in_world[m].isApprox(RestPosition(subject.skeleton, marker.joint) + marker.offset_in_joint,
                                                   1e-15))
        << marker.name;
  }
  ASSERT_EQ(posed.capsules_in_world.size(), subject.capsules.size());
  for (std::size_t c = 0; c < subject.capsules.size(); ++c) {
    const Eigen::Vector3d origin = RestPosition(subject.skeleton, subject.capsules[c].joint);
    EXPECT_TRUE(posed.capsules_in_world[c].a_in_world.isApprox(origin + subject.capsules[c].a_in_joint, 1e-15));
    EXPECT_TRUE(posed.capsules_in_world[c].b_in_world.isApprox(origin + subject.capsules[c].b_in_joint, 1e-15));
    EXPECT_EQ(posed.capsules_in_world[c].radius_m, subject.capsules[c].radius_m);
  }
}

TEST(PoseSubject, MovingTheRootMovesEverythingRigidly) {
  const Subject subject = MakeCmu41Subject();
  const core::Pose rest = core::Pose::Reference(subject.skeleton);
  core::Pose moved = rest;
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d shift(0.5, -0.25, 0.1);
  moved.local_rotations[0] = turn;
  moved.local_translations[0] = turn * rest.local_translations[0] + shift;
  const PosedSubject a = PoseSubject(subject, rest);
  const PosedSubject b = PoseSubject(subject, moved);
  for (std::size_t m = 0; m < a.markers_in_world.size(); ++m) {
    EXPECT_TRUE(b.markers_in_world[m].isApprox(turn * a.markers_in_world[m] + shift, 1e-12));
  }
  for (std::size_t c = 0; c < a.capsules_in_world.size(); ++c) {
    EXPECT_TRUE(b.capsules_in_world[c].a_in_world.isApprox(turn * a.capsules_in_world[c].a_in_world + shift, 1e-12));
  }
}

TEST(PoseSubject, ABentKneeMovesOnlyTheMarkersBelowIt) {
  const Subject subject = MakeCmu41Subject();
  const core::Skeleton& skeleton = subject.skeleton;
  core::Pose pose = core::Pose::Reference(skeleton);
  const int knee = skeleton.FindJoint("LeftLeg");
  pose.local_rotations[knee] = RotationFromJointAngles(skeleton.joint(knee), {std::numbers::pi / 2, 0.0, 0.0});
  const PosedSubject rest = PoseSubject(subject, core::Pose::Reference(skeleton));
  const PosedSubject bent = PoseSubject(subject, pose);
  for (std::size_t m = 0; m < subject.marker_set.markers.size(); ++m) {
    const std::string& name = subject.marker_set.markers[m].name;
    const bool below = name == "LSHN" || name == "LANK" || name == "LHEE" || name == "LMT5" || name == "LTOE";
    const double moved = (bent.markers_in_world[m] - rest.markers_in_world[m]).norm();
    if (below) {
      EXPECT_GT(moved, 0.1) << name;
    } else {
      EXPECT_EQ(moved, 0.0) << name;
    }
  }
  // The ankle swings back (+y) to knee height.
  const int ankle = skeleton.FindJoint("LeftFoot");
  EXPECT_NEAR(bent.world_from_joint[ankle].translation.z(), bent.world_from_joint[knee].translation.z(), 1e-12);
  EXPECT_GT(bent.world_from_joint[ankle].translation.y(), 0.4);
}

TEST(PoseSubject, PoseOfTheWrongSizeIsAnError) {
  const Subject subject = MakeCmu41Subject();
  core::Pose pose = core::Pose::Reference(subject.skeleton);
  pose.local_rotations.pop_back();
  EXPECT_THROW(PoseSubject(subject, pose), core::Error);
}

TEST(MarkerTrajectoriesFromMotion, HoldsEveryMarkerOfEveryFrame) {
  const Subject subject = MakeCmu41Subject();
  core::Motion motion;
  motion.rate_hz = 100.0;
  for (int frame = 0; frame < 3; ++frame) {
    core::Pose pose = core::Pose::Reference(subject.skeleton);
    pose.local_translations[0].x() += 0.1 * frame;
    motion.frames.push_back(pose);
  }
  const core::MarkerTrajectories trajectories = MarkerTrajectoriesFromMotion(subject, motion);
  ASSERT_EQ(trajectories.FrameCount(), 3);
  ASSERT_EQ(trajectories.MarkerCount(), 41);
  EXPECT_EQ(trajectories.RateHz(), 100.0);
  EXPECT_EQ(trajectories.FirstFrame(), 1);
  EXPECT_EQ(trajectories.MissingCount(), 0);
  for (int frame = 0; frame < 3; ++frame) {
    const PosedSubject posed = PoseSubject(subject, motion.frames[frame]);
    for (int m = 0; m < 41; ++m) {
      const core::MarkerSample& sample = trajectories.At(frame, m);
      EXPECT_EQ(trajectories.Names()[m], subject.marker_set.markers[m].name);
      EXPECT_EQ(sample.state, core::SampleState::kMeasured);
      EXPECT_EQ(sample.residual_m, 0.0);
      EXPECT_EQ(sample.camera_mask, 0u);
      EXPECT_EQ(sample.p_in_world, posed.markers_in_world[m]);
    }
  }
  EXPECT_NEAR(trajectories.At(2, 0).p_in_world.x() - trajectories.At(0, 0).p_in_world.x(), 0.2, 1e-12);
}

}  // namespace
}  // namespace opticap::synthetic
