#include "opticap/synthetic/subject.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "opticap/core/error.h"
#include "opticap/io/c3d_reader.h"
#include "opticap/io/c3d_trajectories.h"
#include "opticap/synthetic/joint_angles.h"
#include "opticap/synthetic/subject_pose.h"

namespace opticap::synthetic {
namespace {

namespace fs = std::filesystem;

double DistanceToSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& p) {
  const Eigen::Vector3d ab = b - a;
  const double t = ab.squaredNorm() > 0.0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

PosedSubject TPose(const Subject& subject) { return PoseSubject(subject, core::Pose::Reference(subject.skeleton)); }

Eigen::Vector3d MarkerInTPose(const Subject& subject, const std::string& label) {
  const int index = subject.marker_set.Find(label);
  EXPECT_GE(index, 0) << label;
  return TPose(subject).markers_in_world[index];
}

TEST(Cmu41Subject, HasTheCmuMarkerLabelsInOrder) {
  const Subject subject = MakeCmu41Subject();
  ASSERT_EQ(subject.marker_set.markers.size(), 41u);
  for (std::size_t i = 0; i < kCmu41MarkerLabels.size(); ++i) {
    EXPECT_EQ(subject.marker_set.markers[i].name, kCmu41MarkerLabels[i]);
  }
  EXPECT_NO_THROW(subject.marker_set.Check(subject.skeleton.JointCount()));
}

TEST(Cmu41Subject, LabelsAreThoseOfTheRealCmuTake) {
  const fs::path path = fs::path(OPTICAP_SHARED_DATA_DIR) / "c3d" / "85_02.c3d";
  if (!fs::exists(path)) GTEST_SKIP() << "real test data missing: " << path << " (set OPTICAP_SHARED_DATA_DIR)";
  const core::MarkerTrajectories take = io::TrajectoriesFromC3d(io::ReadC3d(path));
  ASSERT_EQ(take.MarkerCount(), 41);
  for (int i = 0; i < 41; ++i) EXPECT_EQ(take.Names()[i], "Male:" + std::string(kCmu41MarkerLabels[i]));
}

TEST(Cmu41Subject, SkeletonHasCmuNamesTypesAndLimits) {
  const Subject subject = MakeCmu41Subject();
  const core::Skeleton& skeleton = subject.skeleton;
  const std::map<std::string, core::JointType> expected = {
      {"Hips", core::JointType::kFreeRoot},         {"LowerBack", core::JointType::kBall},
      {"Spine", core::JointType::kBall},            {"Spine1", core::JointType::kBall},
      {"Neck", core::JointType::kBall},             {"Neck1", core::JointType::kBall},
      {"Head", core::JointType::kBall},             {"LeftShoulder", core::JointType::kBall},
      {"LeftArm", core::JointType::kBall},          {"LeftForeArm", core::JointType::kUniversal},
      {"LeftHand", core::JointType::kUniversal},    {"RightArm", core::JointType::kBall},
      {"RightForeArm", core::JointType::kUniversal},    {"RightHand", core::JointType::kUniversal},
      {"LeftUpLeg", core::JointType::kBall},        {"LeftLeg", core::JointType::kHinge},
      {"LeftFoot", core::JointType::kUniversal},    {"LeftToeBase", core::JointType::kHinge},
      {"RightUpLeg", core::JointType::kBall},       {"RightLeg", core::JointType::kHinge},
      {"RightFoot", core::JointType::kUniversal},   {"RightToeBase", core::JointType::kHinge},
      {"Head/EndSite", core::JointType::kFixed},    {"LeftHand/EndSite", core::JointType::kFixed},
      {"RightToeBase/EndSite", core::JointType::kFixed},
  };
  for (const auto& [name, type] : expected) {
    const int index = skeleton.FindJoint(name);
    ASSERT_GE(index, 0) << name;
    EXPECT_EQ(skeleton.joint(index).type, type) << name;
  }
  ASSERT_EQ(skeleton.Roots(), std::vector<int>{skeleton.FindJoint("Hips")});
  EXPECT_EQ(skeleton.joint(skeleton.FindJoint("LeftArm")).parent, skeleton.FindJoint("LeftShoulder"));

  for (const core::Joint& joint : skeleton.joints()) {
    const bool moves = joint.type != core::JointType::kFreeRoot && joint.type != core::JointType::kFixed;
    EXPECT_EQ(joint.limits.enabled, moves) << joint.name;
    // The T-pose is within the limits, and every range is a real one.
    EXPECT_TRUE(WithinJointLimits(joint, Eigen::Vector3d::Zero())) << joint.name;
    for (int i = 0; i < JointAngleCount(joint.type) && moves; ++i) {
      EXPECT_GT(joint.limits.max_rad[i] - joint.limits.min_rad[i], 0.1) << joint.name;
    }
  }
  for (const std::string name : {"LeftLeg", "RightLeg", "LeftForeArm", "RightForeArm"}) {
    const core::JointLimits& limits = skeleton.joint(skeleton.FindJoint(name)).limits;
    EXPECT_NEAR(limits.min_rad[0], 0.0, 1e-12) << name;  // no hyperextension
    EXPECT_NEAR(limits.max_rad[0] * 180.0 / std::numbers::pi, 150.0, 1e-9) << name;
  }
  // The forearm's own turn, pronation, a quarter turn either way of the
  // T-pose's palm-down.
  for (const std::string name : {"LeftForeArm", "RightForeArm"}) {
    const core::Joint& joint = skeleton.joint(skeleton.FindJoint(name));
    EXPECT_NEAR(std::abs(joint.axis_b.x()), 1.0, 1e-12) << name;  // its long axis
    EXPECT_NEAR(joint.limits.min_rad[1] * 180.0 / std::numbers::pi, -90.0, 1e-9) << name;
    EXPECT_NEAR(joint.limits.max_rad[1] * 180.0 / std::numbers::pi, 90.0, 1e-9) << name;
  }
}

TEST(Cmu41Subject, KneesAndElbowsFlexForwardAndBackAsAnatomy) {
  const Subject subject = MakeCmu41Subject();
  const core::Skeleton& skeleton = subject.skeleton;
  core::Pose pose = core::Pose::Reference(skeleton);
  for (const std::string name : {"LeftLeg", "RightLeg", "LeftForeArm", "RightForeArm"}) {
    const int joint = skeleton.FindJoint(name);
    pose.local_rotations[joint] = RotationFromJointAngles(skeleton.joint(joint), {1.0, 0.0, 0.0});
  }
  const PosedSubject posed = PoseSubject(subject, pose);
  const PosedSubject rest = TPose(subject);
  const auto moved = [&](const std::string& label) {
    const int index = subject.marker_set.Find(label);
    return posed.markers_in_world[index] - rest.markers_in_world[index];
  };
  // Facing −y: flexed knees take the ankles back (+y), flexed elbows take
  // the wrists forward (−y).
  EXPECT_GT(moved("LANK").y(), 0.2);
  EXPECT_GT(moved("RANK").y(), 0.2);
  EXPECT_LT(moved("LWRA").y(), -0.15);
  EXPECT_LT(moved("RWRA").y(), -0.15);
}

TEST(Cmu41Subject, StandsOnTheFloorFacingMinusYWithTheLeftAtPlusX) {
  const Subject subject = MakeCmu41Subject();
  const PosedSubject posed = TPose(subject);
  double lowest = 1e9;
  for (const Capsule& capsule : posed.capsules_in_world) {
    lowest = std::min(lowest, std::min(capsule.a_in_world.z(), capsule.b_in_world.z()) - capsule.radius_m);
  }
  EXPECT_NEAR(lowest, 0.0, 1e-12);
  const int head_end = subject.skeleton.FindJoint("Head/EndSite");
  EXPECT_NEAR(posed.world_from_joint[head_end].translation.z(), 1.75, 1e-12);

  for (const core::MarkerAttachment& marker : subject.marker_set.markers) {
    const Eigen::Vector3d p = posed.markers_in_world[subject.marker_set.Find(marker.name)];
    EXPECT_GT(p.z(), subject.marker_radius_m) << marker.name;
    if (marker.name == "RBAC" || marker.name[0] == 'R') {
      EXPECT_LT(p.x(), -0.01) << marker.name;
    } else if (marker.name[0] == 'L') {
      EXPECT_GT(p.x(), 0.01) << marker.name;
    }
  }
  for (const std::string front : {"LFWT", "RFWT", "CLAV", "STRN", "LFHD", "RFHD", "LTOE", "LWRA"}) {
    EXPECT_LT(MarkerInTPose(subject, front).y(), -0.04) << front;
  }
  for (const std::string back : {"LBWT", "RBWT", "C7", "T10", "RBAC", "LBHD", "RBHD", "LHEE", "LWRB"}) {
    EXPECT_GT(MarkerInTPose(subject, back).y(), 0.04) << back;
  }
  // Landmarks in their order from the floor up.
  const std::vector<std::string> upwards = {"LHEE", "LANK", "LSHN", "LKNE", "LTHI", "LFWT", "STRN", "CLAV", "LFHD"};
  for (std::size_t i = 1; i < upwards.size(); ++i) {
    EXPECT_LT(MarkerInTPose(subject, upwards[i - 1]).z(), MarkerInTPose(subject, upwards[i]).z()) << upwards[i];
  }
}

TEST(Cmu41Subject, MarkersSitOnTheSkinOutsideEveryCapsule) {
  for (const double height : {1.5, 1.75, 2.0}) {
    const Subject subject = MakeCmu41Subject({height});
    const PosedSubject posed = TPose(subject);
    for (std::size_t m = 0; m < subject.marker_set.markers.size(); ++m) {
      const core::MarkerAttachment& marker = subject.marker_set.markers[m];
      const Eigen::Vector3d& p = posed.markers_in_world[m];
      double own = 1e9;
      for (std::size_t c = 0; c < subject.capsules.size(); ++c) {
        const Capsule& capsule = posed.capsules_in_world[c];
        const double outside = DistanceToSegment(capsule.a_in_world, capsule.b_in_world, p) - capsule.radius_m;
        EXPECT_GE(outside, 0.001) << marker.name << " in capsule " << c << " (height " << height << ")";
        if (subject.capsules[c].joint == marker.joint) own = std::min(own, outside);
      }
      // One marker radius off its own segment's skin; the wrist bar's
      // markers a bar's length further.
      const bool wrist_bar = marker.name.find("WR") == 1;
      EXPECT_NEAR(own, subject.marker_radius_m + (wrist_bar ? 0.027 : 0.0), 1e-9) << marker.name;
    }
  }
}

TEST(Cmu41Subject, ProportionsScaleWithHeight) {
  const Subject small = MakeCmu41Subject({1.5});
  const Subject tall = MakeCmu41Subject({2.0});
  ASSERT_EQ(small.skeleton.JointCount(), tall.skeleton.JointCount());
  for (int i = 0; i < small.skeleton.JointCount(); ++i) {
    EXPECT_TRUE((small.skeleton.joint(i).offset_in_parent * (2.0 / 1.5))
                    .isApprox(tall.skeleton.joint(i).offset_in_parent, 1e-12));
  }
  for (std::size_t c = 0; c < small.capsules.size(); ++c) {
    EXPECT_NEAR(small.capsules[c].radius_m * 2.0 / 1.5, tall.capsules[c].radius_m, 1e-12);
  }
  EXPECT_EQ(tall.height_m, 2.0);
  EXPECT_EQ(tall.marker_radius_m, 0.007);
}

TEST(Cmu41Subject, OptionsAreChecked) {
  EXPECT_THROW(MakeCmu41Subject({0.5}), core::Error);
  EXPECT_THROW(MakeCmu41Subject({std::nan("")}), core::Error);
  SubjectOptions options;
  options.marker_radius_m = 0.0;
  EXPECT_THROW(options.Check(), core::Error);
  options.marker_radius_m = 0.0095;
  EXPECT_NO_THROW(options.Check());
  EXPECT_NEAR(MakeCmu41Subject(options).marker_radius_m, 0.0095, 0.0);
}

// The real CMU take's suit against the subject's: distances between markers
// that ride on one rigid segment, on frame 0, for a subject as tall as the
// CMU performer (estimated from the head markers' height).
TEST(Cmu41Subject, RigidMarkerDistancesAgreeWithTheRealCmuTake) {
  const fs::path path = fs::path(OPTICAP_SHARED_DATA_DIR) / "c3d" / "85_02.c3d";
  if (!fs::exists(path)) GTEST_SKIP() << "real test data missing: " << path << " (set OPTICAP_SHARED_DATA_DIR)";
  const core::MarkerTrajectories take = io::TrajectoriesFromC3d(io::ReadC3d(path));
  const auto real = [&](const std::string& label) {
    const int index = take.FindMarker("Male:" + label);
    EXPECT_GE(index, 0) << label;
    EXPECT_TRUE(take.At(0, index).Present()) << label;
    return take.At(0, index).p_in_world;
  };
  const std::vector<std::string> head = {"LFHD", "RFHD", "LBHD", "RBHD"};
  const Subject reference = MakeCmu41Subject();
  double real_head_z = 0.0;
  double model_head_z = 0.0;
  for (const std::string& label : head) {
    real_head_z += real(label).z();
    model_head_z += MarkerInTPose(reference, label).z();
  }
  const double height = reference.height_m * real_head_z / model_head_z;
  ASSERT_GT(height, 1.4);
  ASSERT_LT(height, 2.1);
  const Subject subject = MakeCmu41Subject({height});

  const std::vector<std::vector<std::string>> rigid_groups = {
      head,
      {"LFWT", "RFWT", "LBWT", "RBWT"},
      {"CLAV", "STRN", "C7", "T10", "RBAC"},
      {"LHEE", "LMT5", "LTOE"},
      {"RHEE", "RMT5", "RTOE"},
      {"LKNE", "LTHI"},
      {"RKNE", "RTHI"},
      {"LANK", "LSHN"},
      {"RANK", "RSHN"},
      {"LUPA", "LELB"},
      {"RUPA", "RELB"},
      {"LFRM", "LWRA", "LWRB"},
      {"RFRM", "RWRA", "RWRB"},
  };
  int pairs = 0;
  for (const std::vector<std::string>& group : rigid_groups) {
    for (std::size_t i = 0; i < group.size(); ++i) {
      for (std::size_t j = i + 1; j < group.size(); ++j) {
        const double measured = (real(group[i]) - real(group[j])).norm();
        const double modelled = (MarkerInTPose(subject, group[i]) - MarkerInTPose(subject, group[j])).norm();
        EXPECT_NEAR(modelled / measured, 1.0, 0.25) << group[i] << "-" << group[j] << ": real " << measured
                                                    << " m, subject " << modelled << " m";
        ++pairs;
      }
    }
  }
  EXPECT_EQ(pairs, 40);
}

}  // namespace
}  // namespace opticap::synthetic
