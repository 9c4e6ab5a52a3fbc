#include "opticap/synthetic/bvh_motion_binding.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "opticap/core/error.h"
#include "opticap/core/forward_kinematics.h"
#include "opticap/io/bvh_reader.h"
#include "opticap/io/bvh_writer.h"
#include "opticap/synthetic/procedural_motion.h"
#include "opticap/synthetic/subject_pose.h"

namespace opticap::synthetic {
namespace {

namespace fs = std::filesystem;

core::Motion SubjectMotion(const Subject& subject, MotionKind kind, int frame_count) {
  ProceduralMotionOptions options;
  options.kind = kind;
  options.frame_count = frame_count;
  options.rate_hz = 60.0;
  return MakeProceduralMotion(subject, options);
}

std::string BvhText(const Subject& subject, const core::Motion& motion, const io::BvhWriteOptions& options = {}) {
  std::ostringstream text;
  io::WriteBvh(text, subject.skeleton, motion, options);
  return text.str();
}

double LargestMarkerDifference(const Subject& subject, const core::Motion& a, const core::Motion& b) {
  const core::MarkerTrajectories ta = MarkerTrajectoriesFromMotion(subject, a);
  const core::MarkerTrajectories tb = MarkerTrajectoriesFromMotion(subject, b);
  EXPECT_EQ(ta.FrameCount(), tb.FrameCount());
  double largest = 0.0;
  for (int frame = 0; frame < std::min(ta.FrameCount(), tb.FrameCount()); ++frame) {
    for (int m = 0; m < ta.MarkerCount(); ++m) {
      largest = std::max(largest, (ta.At(frame, m).p_in_world - tb.At(frame, m).p_in_world).norm());
    }
  }
  return largest;
}

TEST(MotionForSubject, TheSubjectsOwnBvhBindsBackToTheSameMarkers) {
  const Subject subject = MakeCmu41Subject();
  for (const MotionKind kind : {MotionKind::kWalk, MotionKind::kRangeOfMotion, MotionKind::kJump}) {
    const core::Motion original = SubjectMotion(subject, kind, 120);
    const io::BvhFile bvh = io::ReadBvhFromString(BvhText(subject, original), "subject.bvh");
    std::vector<std::string> ignored = {"stale"};
    const core::Motion bound = MotionForSubject(subject, bvh, {}, &ignored);
    EXPECT_TRUE(ignored.empty());
    EXPECT_EQ(bound.rate_hz, 60.0);
    EXPECT_LT(LargestMarkerDifference(subject, original, bound), 1e-6) << ToString(kind);
  }
}

TEST(MotionForSubject, FollowsTheFilesUnitsAndUpAxis) {
  const Subject subject = MakeCmu41Subject();
  const core::Motion original = SubjectMotion(subject, MotionKind::kJog, 60);
  io::BvhWriteOptions write;
  write.file_units_per_metre = 1000.0;
  write.up_axis = io::BvhUpAxis::kZ;
  write.rotation_order = core::EulerOrder::kXYZ;
  const io::BvhFile bvh = io::ReadBvhFromString(BvhText(subject, original, write), "mm_zup.bvh");
  BvhBindingOptions options;
  options.import.metres_per_unit = 0.001;
  options.import.up_axis = io::BvhUpAxis::kZ;
  EXPECT_LT(LargestMarkerDifference(subject, original, MotionForSubject(subject, bvh, options)), 1e-6);
  // The units guessed from the skeleton's size.
  EXPECT_EQ(GuessBvhMetresPerUnit(bvh, io::BvhUpAxis::kZ), 0.001);
  options.guess_metres_per_unit = true;
  options.import.metres_per_unit = -1.0;  // not used when guessing
  EXPECT_LT(LargestMarkerDifference(subject, original, MotionForSubject(subject, bvh, options)), 1e-6);
}

TEST(MotionForSubject, GuessesCommonUnits) {
  const Subject subject = MakeCmu41Subject();
  const core::Motion motion = SubjectMotion(subject, MotionKind::kTPose, 2);
  for (const double metres_per_unit : {0.001, 0.01, 0.0254, 1.0}) {
    io::BvhWriteOptions write;
    write.file_units_per_metre = 1.0 / metres_per_unit;
    const io::BvhFile bvh = io::ReadBvhFromString(BvhText(subject, motion, write), "units.bvh");
    EXPECT_EQ(GuessBvhMetresPerUnit(bvh), metres_per_unit);
  }
}

TEST(MotionForSubject, MatchesNamesLooselyWhenNotExactly) {
  const Subject subject = MakeCmu41Subject();
  const core::Motion original = SubjectMotion(subject, MotionKind::kWalk, 30);
  std::string text = BvhText(subject, original);
  // Rename every joint as "rig:left_arm" would be: a prefix, other case, '_'.
  for (const core::Joint& joint : subject.skeleton.joints()) {
    if (joint.type == core::JointType::kFixed) continue;
    for (const std::string keyword : {"ROOT ", "JOINT "}) {
      const std::string from = keyword + joint.name + "\n";
      const std::size_t at = text.find(from);
      if (at == std::string::npos) continue;
      std::string renamed = "rig:";
      for (const char c : joint.name) {
        if (std::isupper(static_cast<unsigned char>(c)) && renamed.size() > 4) renamed += '_';
        renamed += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      }
      text.replace(at, from.size(), keyword + renamed + "\n");
    }
  }
  ASSERT_NE(text.find("JOINT rig:left_fore_arm"), std::string::npos);
  const io::BvhFile bvh = io::ReadBvhFromString(text, "renamed.bvh");
  EXPECT_LT(LargestMarkerDifference(subject, original, MotionForSubject(subject, bvh)), 1e-6);
}

constexpr const char* kForeignBvh = R"(HIERARCHY
ROOT Pelvis
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Chest
  {
    OFFSET 0 20 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 20 0
    }
  }
  JOINT Hips
  {
    OFFSET 0 -5 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 -5 0
    }
  }
}
MOTION
Frames: 1
Frame Time: 0.01
0 90 0 0 0 0 0 0 0 0 0 0
)";

TEST(MotionForSubject, AForeignSkeletonIsAnErrorNamingTheMissingJoints) {
  const Subject subject = MakeCmu41Subject();
  const io::BvhFile bvh = io::ReadBvhFromString(kForeignBvh, "foreign.bvh");
  try {
    MotionForSubject(subject, bvh);
    FAIL() << "expected an error";
  } catch (const core::Error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("no BVH joint for LeftUpLeg"), std::string::npos) << message;
    EXPECT_NE(message.find("LowerBack"), std::string::npos) << message;
    EXPECT_NE(message.find("LeftForeArm"), std::string::npos) << message;
    EXPECT_NE(message.find("RightToeBase"), std::string::npos) << message;
    EXPECT_EQ(message.find("Hips,"), std::string::npos) << message;  // that one is there
    EXPECT_EQ(message.find("EndSite"), std::string::npos) << message;
  }
  // From the other overloads, the error names the file.
  try {
    MotionForSubject(subject, bvh, fs::path("foreign.bvh"), 0.01);
    FAIL() << "expected an error";
  } catch (const core::FileError& error) {
    EXPECT_EQ(error.path(), fs::path("foreign.bvh"));
    EXPECT_EQ(std::string(error.what()).rfind("foreign.bvh: ", 0), 0u) << error.what();
  }
}

TEST(MotionForSubject, TwoLooseCandidatesAreAnError) {
  const Subject subject = MakeCmu41Subject();
  std::string text = BvhText(subject, SubjectMotion(subject, MotionKind::kTPose, 1));
  // "LeftArm" renamed to two joints that both loosen to "leftarm".
  const std::size_t arm = text.find("JOINT LeftArm\n");
  ASSERT_NE(arm, std::string::npos);
  text.replace(arm, std::string("JOINT LeftArm\n").size(), "JOINT left_arm\n");
  const std::size_t forearm = text.find("JOINT LeftForeArm\n");
  text.replace(forearm, std::string("JOINT LeftForeArm\n").size(), "JOINT Left Arm\n");
  try {
    MotionForSubject(subject, io::ReadBvhFromString(text, "twice.bvh"));
    FAIL() << "expected an error";
  } catch (const core::Error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("several BVH joints could be LeftArm"), std::string::npos) << message;
    EXPECT_NE(message.find("no BVH joint for LeftForeArm"), std::string::npos) << message;
  }
}

TEST(MotionForSubject, ReadsAFileAndScalesTheRootOnRequest) {
  const Subject subject = MakeCmu41Subject();
  const Subject tall = MakeCmu41Subject({2.0});
  const core::Motion original = SubjectMotion(subject, MotionKind::kWalk, 40);
  const fs::path path = fs::path(testing::TempDir()) / "opticap_bvh_binding_walk.bvh";
  io::WriteBvh(path, subject.skeleton, original);

  EXPECT_LT(LargestMarkerDifference(subject, original, MotionForSubject(subject, path)), 1e-6);
  const io::BvhFile bvh = io::ReadBvh(path);
  EXPECT_NEAR(BvhRootTranslationScale(tall, bvh, {}), 2.0 / 1.75, 1e-9);
  BvhBindingOptions options;
  options.scale_root_translation = true;
  const core::Motion scaled = MotionForSubject(tall, path, options);
  for (int frame = 0; frame < original.FrameCount(); ++frame) {
    EXPECT_TRUE(scaled.frames[frame].local_translations[0].isApprox(
        original.frames[frame].local_translations[0] * (2.0 / 1.75), 1e-9));
    for (int j = 0; j < subject.skeleton.JointCount(); ++j) {
      EXPECT_LT(scaled.frames[frame].local_rotations[j].angularDistance(original.frames[frame].local_rotations[j]), 1e-9);
    }
  }
  fs::remove(path);
  EXPECT_THROW(MotionForSubject(subject, path), core::FileError);
}

// A real CMU conversion: its rest pose splays the legs and its hierarchy
// has joints the subject lacks.
TEST(MotionForSubject, RetargetsARealCmuBvhBoneByBone) {
  const fs::path path = fs::path(OPTICAP_SHARED_DATA_DIR) / "bvh" / "cmu_12_01_walk_zyx.bvh";
  if (!fs::exists(path)) GTEST_SKIP() << "real test data missing: " << path << " (set OPTICAP_SHARED_DATA_DIR)";
  const Subject subject = MakeCmu41Subject();
  const io::BvhFile bvh = io::ReadBvh(path);
  EXPECT_NEAR(GuessBvhMetresPerUnit(bvh), 0.0254 / 0.45, 1e-15);

  BvhBindingOptions options;
  options.guess_metres_per_unit = true;
  options.scale_root_translation = true;
  std::vector<std::string> ignored;
  const core::Motion motion = MotionForSubject(subject, bvh, options, &ignored);
  ASSERT_EQ(motion.FrameCount(), bvh.frame_count);
  EXPECT_NEAR(motion.rate_hz, 1.0 / bvh.frame_time_s, 1e-9);
  const std::set<std::string> expected_ignored = {"LHipJoint",      "RHipJoint",       "LeftFingerBase",
                                                  "LeftHandIndex1", "LThumb",          "RightFingerBase",
                                                  "RightHandIndex1", "RThumb"};
  EXPECT_EQ(std::set<std::string>(ignored.begin(), ignored.end()), expected_ignored);

  // Every bone both skeletons have points the same way in every frame.
  io::BvhImportOptions import;
  import.metres_per_unit = GuessBvhMetresPerUnit(bvh);
  const io::BvhMotion source = io::MotionFromBvh(bvh, import);
  const std::vector<std::pair<std::string, std::string>> bones = {
      {"LeftUpLeg", "LeftLeg"}, {"LeftLeg", "LeftFoot"},         {"RightLeg", "RightFoot"},
      {"LeftArm", "LeftForeArm"}, {"RightForeArm", "RightHand"}, {"Spine", "Spine1"},
      {"Neck1", "Head"},          {"LeftFoot", "LeftToeBase"}};
  for (int frame = 0; frame < motion.FrameCount(); frame += 50) {
    const core::WorldPose ours = core::ForwardKinematics(subject.skeleton, motion.frames[frame]);
    const core::WorldPose theirs = core::ForwardKinematics(source.skeleton, source.motion.frames[frame]);
    for (const auto& [from, to] : bones) {
      const auto direction = [](const core::Skeleton& skeleton, const core::WorldPose& world, const std::string& a,
                                const std::string& b) {
        return (world.joint_in_world[skeleton.FindJoint(b)] - world.joint_in_world[skeleton.FindJoint(a)]).normalized();
      };
      EXPECT_LT((direction(subject.skeleton, ours, from, to) - direction(source.skeleton, theirs, from, to)).norm(), 1e-9)
          << from << "→" << to << " at frame " << frame;
    }
    // The root follows the file's, scaled to the subject.
    const double scale = BvhRootTranslationScale(subject, bvh, import);
    EXPECT_TRUE(motion.frames[frame].local_translations[0].isApprox(
        scale * theirs.joint_in_world[source.skeleton.FindJoint("Hips")], 1e-12));
  }
}

}  // namespace
}  // namespace opticap::synthetic
