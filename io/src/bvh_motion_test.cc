#include "opticap/io/bvh_motion.h"

#include <cmath>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "opticap/core/error.h"
#include "opticap/core/forward_kinematics.h"
#include "opticap/io/bvh_reader.h"

namespace opticap::io {
namespace {

constexpr double kPi = std::numbers::pi;

Eigen::Matrix3d Rotation(int axis, double degrees) {
  return Eigen::AngleAxisd(degrees * kPi / 180.0, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}

BvhFile Read(const std::string& text) { return ReadBvhFromString(text, "test.bvh"); }

// ROOT R at the origin with rotation channels `channels`, child C at
// (1, 2, 3), its End Site at (0, 0, 4).
std::string TwoJoints(const std::string& channels, const std::string& frame) {
  return "HIERARCHY\nROOT R\n{\n OFFSET 0 0 0\n CHANNELS 3 " + channels +
         "\n JOINT C\n {\n  OFFSET 1 2 3\n  CHANNELS 3 Xrotation Yrotation Zrotation\n"
         "  End Site\n  {\n   OFFSET 0 0 4\n  }\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.01\n" +
         frame + "\n";
}

TEST(BvhMotion, RotationIsTheProductOfChannelsInListedOrder) {
  // Each of the six orders, checked against rotation matrices multiplied
  // here: "Zrotation Xrotation Yrotation" with values a b c is Rz(a)·Rx(b)·Ry(c).
  const char* letters[] = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};
  const double a = 30, b = -50, c = 70;
  for (const char* order : letters) {
    std::string channels;
    for (int i = 0; i < 3; ++i) channels += std::string(1, order[i]) + "rotation ";
    const BvhFile file = Read(TwoJoints(channels, "30 -50 70 10 20 -30"));
    const Eigen::Matrix3d root = Rotation(order[0] - 'X', a) * Rotation(order[1] - 'X', b) * Rotation(order[2] - 'X', c);
    const Eigen::Matrix3d child = Rotation(0, 10) * Rotation(1, 20) * Rotation(2, -30);
    const std::vector<Eigen::Vector3d> positions = BvhJointPositions(file, 0);
    ASSERT_EQ(positions.size(), 3u);
    EXPECT_LT(positions[0].norm(), 1e-15);
    EXPECT_LT((positions[1] - root * Eigen::Vector3d(1, 2, 3)).norm(), 1e-12) << order;
    EXPECT_LT((positions[2] - (root * Eigen::Vector3d(1, 2, 3) + root * child * Eigen::Vector3d(0, 0, 4))).norm(), 1e-12)
        << order;
    const core::Pose pose = PoseFromBvhFrame(file, 0, BvhImportOptions::AsWritten());
    EXPECT_LT((pose.local_rotations[0].toRotationMatrix() - root).norm(), 1e-12) << order;
    EXPECT_EQ(MotionFromBvh(file, BvhImportOptions::AsWritten()).rotation_orders[0], core::ParseEulerOrder(order));
  }
}

TEST(BvhMotion, PositionChannelsReplaceTheOffset) {
  const std::string text =
      "HIERARCHY\n"
      "ROOT R\n{\n OFFSET 100 200 300\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      " JOINT A\n {\n  OFFSET 1 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "  JOINT B\n  {\n   OFFSET 0 1 0\n   CHANNELS 2 Yposition Zrotation\n"
      "   End Site\n   {\n    OFFSET 0 0 1\n   }\n  }\n }\n}\n"
      "MOTION\nFrames: 2\nFrame Time: 0.01\n"
      "5 6 7 0 0 0 0 3 0 0 0 0 9 0\n"
      "5 6 7 90 0 0 0 3 0 0 0 0 9 0\n";
  const BvhFile file = Read(text);
  // Frame 0: no rotation. The root stands at its position channels (its
  // OFFSET is ignored), A at (0, 3, 0) from the root (not its OFFSET), B at
  // (0, 9, 0) from A: its X and Z components come from no channel and are 0.
  const std::vector<Eigen::Vector3d> rest = BvhJointPositions(file, 0);
  EXPECT_EQ(rest[0], Eigen::Vector3d(5, 6, 7));
  EXPECT_EQ(rest[1], Eigen::Vector3d(5, 9, 7));
  EXPECT_EQ(rest[2], Eigen::Vector3d(5, 18, 7));
  EXPECT_EQ(rest[3], Eigen::Vector3d(5, 18, 8));
  // Frame 1: the root turns 90° about Z; everything below swings with it.
  const std::vector<Eigen::Vector3d> turned = BvhJointPositions(file, 1);
  EXPECT_LT((turned[1] - Eigen::Vector3d(5 - 3, 6, 7)).norm(), 1e-12);
  EXPECT_LT((turned[2] - Eigen::Vector3d(5 - 12, 6, 7)).norm(), 1e-12);
  // The skeleton keeps the OFFSETs as its reference pose.
  const core::Skeleton skeleton = SkeletonFromBvh(file, BvhImportOptions::AsWritten());
  EXPECT_EQ(skeleton.joint(0).offset_in_parent, Eigen::Vector3d(100, 200, 300));
  EXPECT_EQ(skeleton.joint(1).offset_in_parent, Eigen::Vector3d(1, 0, 0));
}

TEST(BvhMotion, RootWithoutPositionChannelsStandsAtItsOffset) {
  const std::string text = "HIERARCHY\nROOT R\n{\n OFFSET 1 2 3\n CHANNELS 1 Yrotation\n End Site\n {\n  OFFSET 1 0 0\n }\n}\n"
                           "MOTION\nFrames: 1\nFrame Time: 1\n90\n";
  const std::vector<Eigen::Vector3d> positions = BvhJointPositions(Read(text), 0);
  EXPECT_EQ(positions[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_LT((positions[1] - Eigen::Vector3d(1, 2, 2)).norm(), 1e-12);  // Ry(90°)·x = -z
}

TEST(BvhMotion, SeveralRootsAreIndependent) {
  const std::string text =
      "HIERARCHY\n"
      "ROOT A\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n End Site\n {\n  OFFSET 0 1 0\n }\n}\n"
      "ROOT B\n{\n OFFSET 5 0 0\n CHANNELS 1 Xrotation\n End Site\n {\n  OFFSET 0 1 0\n }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 1\n1 2 3 90\n";
  const std::vector<Eigen::Vector3d> positions = BvhJointPositions(Read(text), 0);
  EXPECT_EQ(positions[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(positions[1], Eigen::Vector3d(1, 3, 3));
  EXPECT_EQ(positions[2], Eigen::Vector3d(5, 0, 0));
  EXPECT_LT((positions[3] - Eigen::Vector3d(5, 0, 1)).norm(), 1e-12);  // Rx(90°)·y = z
}

TEST(BvhMotion, UnusualRotationSetsMultiplyAsListed) {
  // "Xrotation Xrotation" adds up; a joint with two rotations is universal.
  const std::string text =
      "HIERARCHY\nROOT R\n{\n OFFSET 0 0 0\n CHANNELS 2 Xrotation Xrotation\n"
      " JOINT U\n {\n  OFFSET 0 1 0\n  CHANNELS 2 Zrotation Yrotation\n"
      "  End Site\n  {\n   OFFSET 0 1 0\n  }\n }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 1\n40 50 90 33\n";
  const BvhFile file = Read(text);
  const std::vector<Eigen::Vector3d> positions = BvhJointPositions(file, 0);
  const Eigen::Matrix3d root = Rotation(0, 90);
  EXPECT_LT((positions[1] - root * Eigen::Vector3d(0, 1, 0)).norm(), 1e-12);
  EXPECT_LT((positions[2] - (positions[1] + root * Rotation(2, 90) * Rotation(1, 33) * Eigen::Vector3d(0, 1, 0))).norm(),
            1e-12);
  const BvhMotion motion = MotionFromBvh(file, BvhImportOptions::AsWritten());
  EXPECT_EQ(motion.rotation_orders[0], std::nullopt);
  EXPECT_EQ(motion.rotation_orders[1], std::nullopt);
  EXPECT_EQ(motion.skeleton.joint(1).type, core::JointType::kUniversal);
  EXPECT_EQ(motion.skeleton.joint(1).axis_a, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(motion.skeleton.joint(1).axis_b, Eigen::Vector3d::UnitY());
}

TEST(BvhMotion, SkeletonNamesTypesAndRate) {
  const std::string text =
      "HIERARCHY\nROOT R\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      " JOINT H\n {\n  OFFSET 0 1 0\n  CHANNELS 1 Xrotation\n  End Site\n  {\n   OFFSET 0 1 0\n  }\n }\n"
      " JOINT F\n {\n  OFFSET 0 1 0\n  CHANNELS 0\n  End Site\n  {\n   OFFSET 0 1 0\n  }\n }\n}\n"
      "MOTION\nFrames: 3\nFrame Time: 0.025\n"
      "0 0 0 0 0 0 0\n0 0 0 0 0 0 0\n0 0 0 0 0 0 0\n";
  const BvhMotion motion = MotionFromBvh(Read(text), BvhImportOptions::AsWritten());
  ASSERT_EQ(motion.skeleton.JointCount(), 5);
  EXPECT_EQ(motion.skeleton.joint(0).type, core::JointType::kFreeRoot);
  EXPECT_EQ(motion.skeleton.joint(1).type, core::JointType::kHinge);
  EXPECT_EQ(motion.skeleton.joint(1).axis_a, Eigen::Vector3d::UnitX());
  EXPECT_EQ(motion.skeleton.joint(2).name, "H/EndSite");
  EXPECT_EQ(motion.skeleton.joint(2).type, core::JointType::kFixed);
  EXPECT_EQ(motion.skeleton.joint(3).type, core::JointType::kFixed);
  EXPECT_EQ(motion.skeleton.joint(4).name, "F/EndSite");
  EXPECT_EQ(motion.motion.FrameCount(), 3);
  EXPECT_DOUBLE_EQ(motion.motion.rate_hz, 40.0);
  EXPECT_EQ(motion.rotation_orders[0], core::EulerOrder::kZXY);
  EXPECT_EQ(motion.rotation_orders[2], std::nullopt);
}

TEST(BvhMotion, ScalesUnitsAndTurnsYUpIntoZUp) {
  // A Y-up file in centimetres: a joint 10 cm above the root, another 10 cm
  // forward (+Z in a Y-up file is toward the viewer; it becomes -Y in
  // opticap's world: x = x_bvh, y = -z_bvh, z = y_bvh).
  const std::string text =
      "HIERARCHY\nROOT R\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      " JOINT Up\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "  End Site\n  {\n   OFFSET 0 0 10\n  }\n }\n}\n"
      "MOTION\nFrames: 2\nFrame Time: 0.01\n"
      "100 50 -20 0 0 0 0 0 0\n"
      "100 50 -20 0 0 0 0 0 90\n";
  const BvhFile file = Read(text);
  const BvhImportOptions options{0.01, BvhUpAxis::kY};
  const BvhMotion motion = MotionFromBvh(file, options);
  EXPECT_LT((motion.skeleton.joint(1).offset_in_parent - Eigen::Vector3d(0, 0, 0.1)).norm(), 1e-15);
  EXPECT_LT((motion.skeleton.joint(2).offset_in_parent - Eigen::Vector3d(0, -0.1, 0)).norm(), 1e-15);
  for (int frame = 0; frame < 2; ++frame) {
    const std::vector<Eigen::Vector3d> in_file = BvhJointPositions(file, frame);
    const core::WorldPose world = core::ForwardKinematics(motion.skeleton, motion.motion.frames[frame]);
    for (std::size_t j = 0; j < in_file.size(); ++j) {
      const Eigen::Vector3d expected(in_file[j].x() * 0.01, -in_file[j].z() * 0.01, in_file[j].y() * 0.01);
      EXPECT_LT((world.joint_in_world[j] - expected).norm(), 1e-14) << "frame " << frame << " joint " << j;
    }
  }
  // Frame 1: Yrotation 90° of "Up" (about the file's vertical) turns its End
  // Site from +Z_bvh to +X_bvh: 10 cm along +x of the world.
  const core::WorldPose turned = core::ForwardKinematics(motion.skeleton, motion.motion.frames[1]);
  EXPECT_LT((turned.joint_in_world[2] - Eigen::Vector3d(1.1, 0.2, 0.6)).norm(), 1e-14);

  // A Z-up file is only scaled.
  const BvhMotion z_up = MotionFromBvh(file, {0.0254, BvhUpAxis::kZ});
  EXPECT_LT((z_up.skeleton.joint(1).offset_in_parent - Eigen::Vector3d(0, 0.254, 0)).norm(), 1e-15);
}

TEST(BvhMotion, RejectsBadOptionsAndFrames) {
  const BvhFile file = Read(TwoJoints("Xrotation Yrotation Zrotation", "0 0 0 0 0 0"));
  EXPECT_THROW(SkeletonFromBvh(file, {0.0, BvhUpAxis::kY}), core::Error);
  EXPECT_THROW(SkeletonFromBvh(file, {-1.0, BvhUpAxis::kY}), core::Error);
  EXPECT_THROW(SkeletonFromBvh(file, {std::nan(""), BvhUpAxis::kY}), core::Error);
  EXPECT_THROW(PoseFromBvhFrame(file, 1, BvhImportOptions::AsWritten()), core::Error);
  EXPECT_THROW(PoseFromBvhFrame(file, -1, BvhImportOptions::AsWritten()), core::Error);
  // An offset that overflows once scaled.
  BvhFile patched = file;
  patched.joints[1].offset.x() = 1e308;
  EXPECT_THROW(SkeletonFromBvh(patched, {10.0, BvhUpAxis::kZ}), core::Error);
}

}  // namespace
}  // namespace opticap::io
