#include "opticap/io/bvh_writer.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "io_test_support.h"
#include "opticap/core/error.h"
#include "opticap/core/forward_kinematics.h"
#include "opticap/io/bvh_motion.h"
#include "opticap/io/bvh_reader.h"
#include "opticap/io/bvh_units.h"

namespace opticap::io {
namespace {

using ::testing::HasSubstr;
using testing::TextLines;

constexpr core::EulerOrder kOrders[] = {core::EulerOrder::kXYZ, core::EulerOrder::kXZY, core::EulerOrder::kYXZ,
                                        core::EulerOrder::kYZX, core::EulerOrder::kZXY, core::EulerOrder::kZYX};

core::Joint MakeJoint(const std::string& name, int parent, const Eigen::Vector3d& offset, core::JointType type) {
  core::Joint joint;
  joint.name = name;
  joint.parent = parent;
  joint.offset_in_parent = offset;
  joint.type = type;
  return joint;
}

// A small Z-up skeleton in metres, listed parents first but not depth first
// (the End Sites come last).
core::Skeleton TestSkeleton() {
  using core::JointType;
  return core::Skeleton({
      MakeJoint("Hips", -1, {0.0, 0.0, 0.9}, JointType::kFreeRoot),          // 0
      MakeJoint("Spine", 0, {0.0, 0.0, 0.1}, JointType::kBall),              // 1
      MakeJoint("Head", 1, {0.0, 0.02, 0.3}, JointType::kBall),              // 2
      MakeJoint("LeftArm", 1, {0.2, 0.0, 0.2}, JointType::kBall),            // 3
      MakeJoint("Head/EndSite", 2, {0.0, 0.0, 0.1}, JointType::kFixed),      // 4
      MakeJoint("LeftArm/EndSite", 3, {0.3, 0.0, 0.0}, JointType::kFixed),   // 5
  });
}

Eigen::Quaterniond RandomRotation(std::mt19937& random) {
  std::normal_distribution<double> normal;
  return Eigen::Quaterniond(normal(random), normal(random), normal(random), normal(random)).normalized();
}

core::Motion TestMotion(const core::Skeleton& skeleton, int frames, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> position(-1.0, 1.0);
  core::Motion motion;
  motion.rate_hz = 120.0;
  for (int f = 0; f < frames; ++f) {
    core::Pose pose = core::Pose::Reference(skeleton);
    for (int j = 0; j < skeleton.JointCount(); ++j) pose.local_rotations[j] = RandomRotation(random);
    pose.local_translations[0] = Eigen::Vector3d(position(random), position(random), 0.9 + 0.1 * position(random));
    motion.frames.push_back(pose);
  }
  return motion;
}

std::string Write(const core::Skeleton& skeleton, const core::Motion& motion, const BvhWriteOptions& options) {
  std::ostringstream stream;
  WriteBvh(stream, skeleton, motion, options);
  return stream.str();
}

std::string Trimmed(const std::string& line) {
  const std::size_t start = line.find_first_not_of(" \t");
  return start == std::string::npos ? "" : line.substr(start);
}

// World positions by joint name, in metres and opticap's Z-up world, of a
// written file read back with matching options.
void ExpectSameWorldPositions(const core::Skeleton& skeleton, const core::Motion& motion, const std::string& text,
                              const BvhImportOptions& import, double tolerance_m) {
  const BvhFile file = ReadBvhFromString(text, "written.bvh");
  const BvhMotion read = MotionFromBvh(file, import);
  ASSERT_EQ(read.skeleton.JointCount(), skeleton.JointCount());
  ASSERT_EQ(read.motion.FrameCount(), motion.FrameCount());
  for (int f = 0; f < motion.FrameCount(); ++f) {
    const core::WorldPose expected = core::ForwardKinematics(skeleton, motion.frames[f]);
    const core::WorldPose actual = core::ForwardKinematics(read.skeleton, read.motion.frames[f]);
    for (int j = 0; j < skeleton.JointCount(); ++j) {
      const int k = read.skeleton.FindJoint(skeleton.joint(j).name);
      ASSERT_GE(k, 0) << skeleton.joint(j).name;
      EXPECT_LT((actual.joint_in_world[k] - expected.joint_in_world[j]).norm(), tolerance_m)
          << "frame " << f << " joint " << skeleton.joint(j).name;
    }
  }
}

TEST(BvhWriter, EveryOrderAndUpAxisKeepsWorldPositions) {
  const core::Skeleton skeleton = TestSkeleton();
  const core::Motion motion = TestMotion(skeleton, 20, 7);
  for (const core::EulerOrder order : kOrders) {
    for (const BvhUpAxis up : {BvhUpAxis::kY, BvhUpAxis::kZ}) {
      SCOPED_TRACE(std::string(core::ToString(order)) + " up " + std::string(ToString(up)));
      BvhWriteOptions options;
      options.rotation_order = order;
      options.up_axis = up;
      const std::string text = Write(skeleton, motion, options);
      ExpectSameWorldPositions(skeleton, motion, text, {0.01, up}, 1e-12);
      const BvhFile file = ReadBvhFromString(text, "written.bvh");
      for (const BvhJoint& joint : file.joints) {
        if (!joint.end_site) {
          EXPECT_EQ(BvhRotationOrder(joint), order) << joint.name;
        }
      }
    }
  }
}

TEST(BvhWriter, WritesLineByLineDepthFirst) {
  const core::Skeleton skeleton = TestSkeleton();
  const core::Motion motion = TestMotion(skeleton, 3, 1);
  const std::vector<std::string> lines = TextLines(Write(skeleton, motion, {}));
  std::vector<std::string> keywords;
  for (const std::string& line : lines) keywords.push_back(Trimmed(line).substr(0, Trimmed(line).find(' ')));
  const std::vector<std::string> expected_keywords = {
      "HIERARCHY", "ROOT", "{", "OFFSET", "CHANNELS",                         // Hips
      "JOINT", "{", "OFFSET", "CHANNELS",                                      // Spine
      "JOINT", "{", "OFFSET", "CHANNELS", "End", "{", "OFFSET", "}", "}",      // Head
      "JOINT", "{", "OFFSET", "CHANNELS", "End", "{", "OFFSET", "}", "}",      // LeftArm
      "}", "}", "MOTION", "Frames:", "Frame"};
  ASSERT_GE(keywords.size(), expected_keywords.size() + 3);
  EXPECT_EQ(std::vector<std::string>(keywords.begin(), keywords.begin() + expected_keywords.size()), expected_keywords);
  EXPECT_EQ(lines.size(), expected_keywords.size() + 3);  // one line per frame
  EXPECT_EQ(lines[1], "ROOT Hips");
  EXPECT_EQ(Trimmed(lines[13]), "End Site");
  EXPECT_EQ(Trimmed(lines[4]), "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation");
  EXPECT_EQ(Trimmed(lines[8]), "CHANNELS 3 Zrotation Xrotation Yrotation");
  EXPECT_EQ(lines[lines.size() - 5], "Frames: 3");

  const BvhFile file = ReadBvhFromString(Write(skeleton, motion, {}), "written.bvh");
  std::vector<std::string> names;
  for (const BvhJoint& joint : file.joints) names.push_back(joint.name);
  EXPECT_EQ(names, (std::vector<std::string>{"Hips", "Spine", "Head", "Head/EndSite", "LeftArm", "LeftArm/EndSite"}));
  EXPECT_EQ(file.channel_count, 6 + 3 * 3);
  for (int f = 0; f < 3; ++f) {
    EXPECT_EQ(std::vector<double>(file.Frame(f).begin(), file.Frame(f).end()).size(), 15u);
  }
}

TEST(BvhWriter, FixedLeavesBecomeEndSitesUnderTheReadersNamesOnly) {
  using core::JointType;
  const core::Skeleton skeleton({
      MakeJoint("Hips", -1, {0, 0, 1}, JointType::kFreeRoot),
      MakeJoint("Hips/EndSite", 0, {0, 0, 0.1}, JointType::kFixed),
      MakeJoint("Hips/EndSite2", 0, {0, 0, 0.2}, JointType::kFixed),
      MakeJoint("HeadTop", 0, {0, 0, 0.3}, JointType::kFixed),
      MakeJoint("Hips/EndSite3", 0, {0, 0, 0.4}, JointType::kBall),
  });
  const core::Motion motion = TestMotion(skeleton, 2, 9);
  const std::string text = Write(skeleton, motion, {});
  const BvhFile file = ReadBvhFromString(text, "sites.bvh");
  ASSERT_EQ(file.joints.size(), 5u);
  EXPECT_TRUE(file.joints[1].end_site);
  EXPECT_TRUE(file.joints[2].end_site);
  EXPECT_EQ(file.joints[2].name, "Hips/EndSite2");
  EXPECT_FALSE(file.joints[3].end_site);
  EXPECT_EQ(file.joints[3].name, "HeadTop");
  EXPECT_EQ(file.joints[3].channels.size(), 3u);
  EXPECT_FALSE(file.joints[4].end_site);  // not fixed
  ExpectSameWorldPositions(skeleton, motion, text, {}, 1e-12);
}

TEST(BvhWriter, ConvertsZUpToYUp) {
  // x_bvh = x, y_bvh = z, z_bvh = -y, in centimetres by default.
  const core::Skeleton skeleton = TestSkeleton();
  core::Motion motion = TestMotion(skeleton, 1, 2);
  motion.frames[0].local_rotations.assign(skeleton.JointCount(), Eigen::Quaterniond::Identity());
  motion.frames[0].local_translations[0] = Eigen::Vector3d(0.5, 0.25, 1.0);
  const BvhFile y_up = ReadBvhFromString(Write(skeleton, motion, {}), "y.bvh");
  // Head's offset (0, 0.02, 0.3) m is (0, 30, -2) cm in a Y-up file.
  EXPECT_LT((y_up.joints[2].offset - Eigen::Vector3d(0, 30, -2)).norm(), 1e-12);
  EXPECT_LT((Eigen::Vector3d(y_up.Value(0, 0, 0), y_up.Value(0, 0, 1), y_up.Value(0, 0, 2)) -
             Eigen::Vector3d(50, 100, -25)).norm(),
            1e-12);
  // The root's OFFSET is its reference position.
  EXPECT_LT((y_up.joints[0].offset - Eigen::Vector3d(0, 90, 0)).norm(), 1e-12);
  // With no rotation the head top is 0.1 + 0.3 + 0.1 m above the root at
  // 1.0 m: 1.5 m, along +Y in the file.
  EXPECT_LT(std::abs(BvhJointPositions(y_up, 0)[3].y() - (100 + 50)), 1e-12);

  BvhWriteOptions z_options;
  z_options.up_axis = BvhUpAxis::kZ;
  const BvhFile z_up = ReadBvhFromString(Write(skeleton, motion, z_options), "z.bvh");
  EXPECT_LT((z_up.joints[2].offset - Eigen::Vector3d(0, 2, 30)).norm(), 1e-12);
  EXPECT_LT(std::abs(BvhJointPositions(z_up, 0)[3].z() - 150), 1e-12);

  // A turn about the world's vertical is one about the file's Y: a 30° yaw
  // of the root is Zrotation 30 in a Z-up file, Yrotation 30 in a Y-up one.
  motion.frames[0].local_rotations[0] =
      Eigen::Quaterniond(Eigen::AngleAxisd(30 * std::numbers::pi / 180, Eigen::Vector3d::UnitZ()));
  const BvhFile yawed_y = ReadBvhFromString(Write(skeleton, motion, {}), "y.bvh");
  EXPECT_NEAR(yawed_y.Value(0, 0, 3), 0.0, 1e-12);  // Zrotation
  EXPECT_NEAR(yawed_y.Value(0, 0, 4), 0.0, 1e-12);  // Xrotation
  EXPECT_NEAR(yawed_y.Value(0, 0, 5), 30.0, 1e-12);  // Yrotation
  const BvhFile yawed_z = ReadBvhFromString(Write(skeleton, motion, z_options), "z.bvh");
  EXPECT_NEAR(yawed_z.Value(0, 0, 3), 30.0, 1e-12);
}

TEST(BvhWriter, ScalesToTheChosenUnits) {
  const core::Skeleton skeleton = TestSkeleton();
  const core::Motion motion = TestMotion(skeleton, 4, 3);
  const std::pair<const char*, double> units[] = {{"m", 1.0}, {"cm", 100.0}, {"mm", 1000.0}, {"in", 1 / 0.0254}};
  for (const auto& [name, per_metre] : units) {
    SCOPED_TRACE(name);
    BvhWriteOptions options;
    options.file_units_per_metre = *ParseBvhUnits(name);
    options.up_axis = BvhUpAxis::kZ;
    const std::string text = Write(skeleton, motion, options);
    const BvhFile file = ReadBvhFromString(text, "units.bvh");
    ASSERT_EQ(file.joints[4].name, "LeftArm");
    EXPECT_NEAR(file.joints[4].offset.x(), 0.2 * per_metre, 1e-12 * per_metre);
    ExpectSameWorldPositions(skeleton, motion, text, {1.0 / per_metre, BvhUpAxis::kZ}, 1e-12);
  }
  EXPECT_EQ(ParseBvhUnits("2.5"), 2.5);
  EXPECT_EQ(ParseBvhUnits("km"), std::nullopt);
  EXPECT_EQ(ParseBvhUnits("0"), std::nullopt);
  EXPECT_EQ(ParseBvhUnits("-1"), std::nullopt);
  EXPECT_EQ(ParseBvhUnits("inf"), std::nullopt);
  EXPECT_EQ(ParseBvhUnits(""), std::nullopt);
  EXPECT_EQ(ParseBvhUpAxis("Y"), BvhUpAxis::kY);
  EXPECT_EQ(ParseBvhUpAxis("z"), BvhUpAxis::kZ);
  EXPECT_EQ(ParseBvhUpAxis("x"), std::nullopt);
}

TEST(BvhWriter, PositionChannelsWhereTheMotionMovesAJoint) {
  const core::Skeleton skeleton = TestSkeleton();
  core::Motion motion = TestMotion(skeleton, 3, 4);
  motion.frames[2].local_translations[3] += Eigen::Vector3d(0.0, 0.01, 0.0);  // LeftArm slides in frame 2
  const std::string text = Write(skeleton, motion, {});
  const BvhFile file = ReadBvhFromString(text, "moving.bvh");
  EXPECT_EQ(file.joints[0].channels.size(), 6u);
  EXPECT_EQ(file.joints[1].channels.size(), 3u);
  EXPECT_EQ(file.joints[2].channels.size(), 3u);
  ASSERT_EQ(file.joints[4].name, "LeftArm");
  EXPECT_EQ(file.joints[4].channels.size(), 6u);
  EXPECT_TRUE(IsPosition(file.joints[4].channels[0]));
  ExpectSameWorldPositions(skeleton, motion, text, {}, 1e-12);

  BvhWriteOptions every;
  every.position_channels = BvhPositionChannels::kEveryJoint;
  const BvhFile all = ReadBvhFromString(Write(skeleton, motion, every), "every.bvh");
  for (const BvhJoint& joint : all.joints) {
    EXPECT_EQ(joint.channels.size(), joint.end_site ? 0u : 6u) << joint.name;
  }
  ExpectSameWorldPositions(skeleton, motion, Write(skeleton, motion, every), {}, 1e-12);
}

TEST(BvhWriter, KeepsEachJointsOrderAndTheChannelValues) {
  const std::string original =
      "HIERARCHY\nROOT R\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Xrotation Zrotation Yrotation\n"
      " JOINT A\n {\n  OFFSET 0 5 0\n  CHANNELS 3 Yrotation Zrotation Xrotation\n"
      "  JOINT B\n  {\n   OFFSET 0 5 0\n   CHANNELS 3 Zrotation Yrotation Xrotation\n"
      "   End Site\n   {\n    OFFSET 0 2 0\n   }\n  }\n }\n}\n"
      "MOTION\nFrames: 2\nFrame Time: 0.0333333\n"
      "1.5 90.25 -3 10 -20 30 -40 50 60 70 -80 -170\n"
      "-1.25 91 -3.5 -179.5 89.5 0.001 44.4 -12 13 0 0 0\n";
  const BvhFile file = ReadBvhFromString(original, "mixed.bvh");
  const BvhMotion motion = MotionFromBvh(file, {});
  BvhWriteOptions options;
  options.joint_rotation_orders = motion.rotation_orders;
  const BvhFile again = ReadBvhFromString(Write(motion.skeleton, motion.motion, options), "again.bvh");
  ASSERT_EQ(again.joints.size(), file.joints.size());
  ASSERT_EQ(again.channel_count, file.channel_count);
  for (std::size_t j = 0; j < file.joints.size(); ++j) EXPECT_EQ(again.joints[j].channels, file.joints[j].channels);
  for (std::size_t i = 0; i < file.values.size(); ++i) EXPECT_NEAR(again.values[i], file.values[i], 1e-9) << i;
  EXPECT_NEAR(again.frame_time_s, 0.0333333, 1e-15);
}

TEST(BvhWriter, ShortestRoundTripUnlessDigitsAreGiven) {
  const core::Skeleton skeleton = TestSkeleton();
  core::Motion motion = TestMotion(skeleton, 1, 5);
  motion.frames[0].local_translations[0] = Eigen::Vector3d(0.1234567890123456789, -2.0 / 3.0, 1e-7);
  BvhWriteOptions exact;
  exact.file_units_per_metre = 1.0;
  exact.up_axis = BvhUpAxis::kZ;
  const BvhFile file = ReadBvhFromString(Write(skeleton, motion, exact), "exact.bvh");
  EXPECT_EQ(file.Value(0, 0, 0), 0.1234567890123456789);
  EXPECT_EQ(file.Value(0, 0, 1), -2.0 / 3.0);
  EXPECT_EQ(file.Value(0, 0, 2), 1e-7);
  EXPECT_EQ(file.frame_time_s, 1.0 / 120.0);

  BvhWriteOptions short_numbers = exact;
  short_numbers.significant_digits = 4;
  const std::string text = Write(skeleton, motion, short_numbers);
  const std::vector<std::string> lines = TextLines(text);
  std::istringstream frame(lines.back());
  for (std::string token; frame >> token;) {
    int digits = 0;
    bool leading = true;
    for (const char c : token.substr(0, token.find('e'))) {
      if (c >= '1' && c <= '9') leading = false;
      if (c >= '0' && c <= '9' && !leading) ++digits;
    }
    EXPECT_LE(digits, 4) << token;
  }
  EXPECT_EQ(ReadBvhFromString(text, "short.bvh").Value(0, 0, 1), -0.6667);
}

TEST(BvhWriter, WritesMotionsWithoutFrames) {
  const core::Skeleton skeleton = TestSkeleton();
  core::Motion motion;
  motion.rate_hz = 30;
  const BvhFile file = ReadBvhFromString(Write(skeleton, motion, {}), "empty.bvh");
  EXPECT_EQ(file.frame_count, 0);
  EXPECT_EQ(file.joints.size(), 6u);
}

TEST(BvhWriter, RejectsWhatCannotBeWritten) {
  const core::Skeleton skeleton = TestSkeleton();
  const core::Motion motion = TestMotion(skeleton, 2, 6);
  const auto error_of = [&](const core::Skeleton& s, const core::Motion& m, const BvhWriteOptions& o) {
    try {
      Write(s, m, o);
    } catch (const core::Error& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  BvhWriteOptions options;
  options.file_units_per_metre = 0;
  EXPECT_THAT(error_of(skeleton, motion, options), HasSubstr("file units per metre"));
  options = {};
  options.significant_digits = 18;
  EXPECT_THAT(error_of(skeleton, motion, options), HasSubstr("significant digits"));
  options = {};
  options.joint_rotation_orders.resize(2);
  EXPECT_THAT(error_of(skeleton, motion, options), HasSubstr("2 joint rotation orders for 6 joints"));

  core::Motion bad = motion;
  bad.rate_hz = 0;
  EXPECT_THAT(error_of(skeleton, bad, {}), HasSubstr("rate"));
  bad = motion;
  bad.frames[1].local_rotations.pop_back();
  EXPECT_THAT(error_of(skeleton, bad, {}), HasSubstr("frame 1 has 5 rotations and 6 translations for 6 joints"));
  bad = motion;
  bad.frames[1].local_rotations[2].w() = std::nan("");
  EXPECT_THAT(error_of(skeleton, bad, {}), HasSubstr("rotation of joint 'Head' in frame 1"));
  bad = motion;
  bad.frames[0].local_translations[0].x() = INFINITY;
  EXPECT_THAT(error_of(skeleton, bad, {}), HasSubstr("translation of joint 'Hips' in frame 0"));
  EXPECT_THAT(error_of(core::Skeleton(), core::Motion{30, {}}, {}), HasSubstr("no joints"));

  for (const std::string name : {" Hips", "Hips ", "Left  Arm", "Left\nArm", "Left{Arm", "Tab\tArm"}) {
    std::vector<core::Joint> joints = skeleton.joints();
    joints[0].name = name;
    EXPECT_THAT(error_of(core::Skeleton(joints), motion, {}), HasSubstr("cannot be written")) << name;
  }
  std::vector<core::Joint> spaced = skeleton.joints();
  spaced[0].name = "Left Arm";
  const BvhFile file = ReadBvhFromString(Write(core::Skeleton(spaced), motion, {}), "spaced.bvh");
  EXPECT_EQ(file.joints[0].name, "Left Arm");
}

TEST(BvhWriter, ReplacesFilesAtomically) {
  const std::filesystem::path folder = testing::FreshTestFolder("bvh_writer", "atomic");
  const std::filesystem::path path = folder / "take.bvh";
  const core::Skeleton skeleton = TestSkeleton();
  const core::Motion motion = TestMotion(skeleton, 5, 8);
  WriteBvh(path, skeleton, motion);
  const BvhFile written = ReadBvh(path);
  EXPECT_EQ(written.frame_count, 5);

  // A failing write leaves the good file as it was and no temporary file.
  core::Motion bad = motion;
  bad.frames[3].local_translations[0].y() = std::nan("");
  EXPECT_THROW(WriteBvh(path, skeleton, bad), core::Error);
  EXPECT_EQ(ReadBvh(path).values, written.values);
  int entries = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(folder)) ++entries;
  EXPECT_EQ(entries, 1);

  EXPECT_THROW(WriteBvh(folder / "missing" / "take.bvh", skeleton, motion), core::FileError);
  std::filesystem::remove_all(folder);
}

}  // namespace
}  // namespace opticap::io
