#include "opticap/synthetic/procedural_motion.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "opticap/core/error.h"
#include "opticap/synthetic/capture_volume.h"
#include "opticap/synthetic/joint_angles.h"
#include "opticap/synthetic/subject_pose.h"

namespace opticap::synthetic {
namespace {

constexpr double kPi = std::numbers::pi;

ProceduralMotionOptions Options(MotionKind kind, int frame_count = 240) {
  ProceduralMotionOptions options;
  options.kind = kind;
  options.frame_count = frame_count;
  return options;
}

double LowestPoint(const PosedSubject& posed, const Subject& subject, const std::string& joint_prefix) {
  double lowest = 1e9;
  for (std::size_t c = 0; c < posed.capsules_in_world.size(); ++c) {
    const std::string& joint = subject.skeleton.joint(subject.capsules[c].joint).name;
    if (joint.rfind(joint_prefix, 0) != 0) continue;
    const Capsule& capsule = posed.capsules_in_world[c];
    lowest = std::min(lowest, std::min(capsule.a_in_world.z(), capsule.b_in_world.z()) - capsule.radius_m);
  }
  return lowest;
}

// ---------------------------------------------------------------------------
// Names and options.

TEST(MotionKind, NamesRoundTrip) {
  for (const MotionKind kind :
       {MotionKind::kTPose, MotionKind::kRangeOfMotion, MotionKind::kWalk, MotionKind::kJog, MotionKind::kJump}) {
    EXPECT_EQ(ParseMotionKind(ToString(kind)), kind);
  }
  EXPECT_EQ(ToString(MotionKind::kRangeOfMotion), "rom");
  EXPECT_EQ(ParseMotionKind("Walk"), MotionKind::kWalk);
  EXPECT_EQ(ParseMotionKind("TPOSE"), MotionKind::kTPose);
  EXPECT_FALSE(ParseMotionKind("run").has_value());
  EXPECT_FALSE(ParseMotionKind("").has_value());
}

TEST(ProceduralMotionOptions, CheckRejectsWhatCannotBeMade) {
  EXPECT_NO_THROW(ProceduralMotionOptions().Check());
  ProceduralMotionOptions options;
  options.frame_count = 0;
  EXPECT_THROW(options.Check(), core::Error);
  options = {};
  options.rate_hz = 0.0;
  EXPECT_THROW(options.Check(), core::Error);
  options = {};
  options.path_radius_m = 0.2;
  EXPECT_THROW(options.Check(), core::Error);
  options = {};
  options.speed_m_per_s = 3.0;  // too fast a walk
  EXPECT_THROW(options.Check(), core::Error);
  options.kind = MotionKind::kJog;
  EXPECT_THROW(options.Check(), core::Error);  // too tight a turn at that speed
  options.path_radius_m = 2.0;
  EXPECT_NO_THROW(options.Check());
  options.speed_m_per_s = std::nan("");
  EXPECT_THROW(options.Check(), core::Error);
  options.kind = MotionKind::kJump;  // ignores the speed, but not a meaningless one
  EXPECT_THROW(options.Check(), core::Error);
  EXPECT_THROW(MakeProceduralMotion(MakeCmu41Subject(), options), core::Error);
}

TEST(ProceduralMotionOptions, SpeedDefaultsByKind) {
  EXPECT_EQ(ProceduralSpeed(Options(MotionKind::kWalk)), kDefaultWalkSpeedMPerS);
  EXPECT_EQ(ProceduralSpeed(Options(MotionKind::kJog)), kDefaultJogSpeedMPerS);
  EXPECT_EQ(ProceduralSpeed(Options(MotionKind::kJump)), 0.0);
  ProceduralMotionOptions options = Options(MotionKind::kJog);
  options.speed_m_per_s = 3.0;
  EXPECT_EQ(ProceduralSpeed(options), 3.0);
}

TEST(ProceduralMotion, FramesAreThePosesAtTheirTimes) {
  const Subject subject = MakeCmu41Subject();
  for (const MotionKind kind : {MotionKind::kWalk, MotionKind::kRangeOfMotion, MotionKind::kJump}) {
    ProceduralMotionOptions options = Options(kind, 50);
    options.rate_hz = 60.0;
    const core::Motion motion = MakeProceduralMotion(subject, options);
    ASSERT_EQ(motion.FrameCount(), 50);
    EXPECT_EQ(motion.rate_hz, 60.0);
    for (const int frame : {0, 17, 49}) {
      const core::Pose pose = ProceduralPoseAt(subject, options, frame / 60.0);
      for (int j = 0; j < subject.skeleton.JointCount(); ++j) {
        EXPECT_EQ(pose.local_rotations[j].coeffs(), motion.frames[frame].local_rotations[j].coeffs());
        EXPECT_EQ(pose.local_translations[j], motion.frames[frame].local_translations[j]);
      }
    }
  }
}

TEST(ProceduralMotion, NeedsTheCmuJointNames) {
  Subject subject = MakeCmu41Subject();
  std::vector<core::Joint> joints = subject.skeleton.joints();
  joints[subject.skeleton.FindJoint("LeftLeg")].name = "LeftKnee";
  subject.skeleton = core::Skeleton(joints);
  try {
    MakeProceduralMotion(subject, Options(MotionKind::kWalk, 2));
    FAIL() << "expected an error";
  } catch (const core::Error& error) {
    EXPECT_NE(std::string(error.what()).find("LeftLeg"), std::string::npos) << error.what();
  }
}

// ---------------------------------------------------------------------------
// Properties every procedural motion has.

struct MotionCase {
  std::string name;
  MotionKind kind;
  int frame_count;
  double height_m = 1.75;
  std::optional<double> speed_m_per_s;
  double path_radius_m = 1.2;
};

MotionCase Case(std::string name, MotionKind kind, int frame_count, double height_m = 1.75,
                std::optional<double> speed_m_per_s = std::nullopt, double path_radius_m = 1.2) {
  return {std::move(name), kind, frame_count, height_m, speed_m_per_s, path_radius_m};
}

std::string CaseName(const testing::TestParamInfo<MotionCase>& info) { return info.param.name; }

class EveryMotion : public testing::TestWithParam<MotionCase> {
 protected:
  void SetUp() override {
    subject_ = MakeCmu41Subject({GetParam().height_m});
    options_ = Options(GetParam().kind, GetParam().frame_count);
    options_.speed_m_per_s = GetParam().speed_m_per_s;
    options_.path_radius_m = GetParam().path_radius_m;
    motion_ = MakeProceduralMotion(subject_, options_);
    trajectories_ = MarkerTrajectoriesFromMotion(subject_, motion_);
  }

  Subject subject_;
  ProceduralMotionOptions options_;
  core::Motion motion_;
  core::MarkerTrajectories trajectories_;
};

TEST_P(EveryMotion, StaysWithinTheJointLimitsAndTypes) {
  for (int frame = 0; frame < motion_.FrameCount(); ++frame) {
    for (int j = 0; j < subject_.skeleton.JointCount(); ++j) {
      const core::Joint& joint = subject_.skeleton.joint(j);
      const Eigen::Quaterniond& rotation = motion_.frames[frame].local_rotations[j];
      ASSERT_TRUE(WithinJointLimits(joint, JointAnglesFromRotation(joint, rotation), 1e-6))
          << joint.name << " at frame " << frame << ": "
          << JointAnglesFromRotation(joint, rotation).transpose() * 180.0 / kPi << " deg";
      if (joint.type != core::JointType::kFreeRoot) {
        ASSERT_LT(JointTypeResidual(joint, rotation), 1e-6) << joint.name << " at frame " << frame;
      }
    }
  }
}

TEST_P(EveryMotion, KeepsMarkersInTheCaptureVolumeAndAboveTheFloor) {
  // The default volume, or for a wider circle one that leaves it as much room.
  CaptureVolume volume;
  volume.size_m.head<2>() += Eigen::Vector2d::Constant(2.0 * (options_.path_radius_m - 1.2));
  for (int frame = 0; frame < trajectories_.FrameCount(); ++frame) {
    for (int m = 0; m < trajectories_.MarkerCount(); ++m) {
      const Eigen::Vector3d& p = trajectories_.At(frame, m).p_in_world;
      ASSERT_TRUE(volume.Contains(p)) << trajectories_.Names()[m] << " at frame " << frame << ": " << p.transpose();
      ASSERT_GE(p.z(), subject_.marker_radius_m) << trajectories_.Names()[m] << " at frame " << frame;
    }
    // The body does not sink into the floor either (a foot starting to
    // move may graze it by a few micrometres).
    const PosedSubject posed = PoseSubject(subject_, motion_.frames[frame]);
    ASSERT_GE(LowestPoint(posed, subject_, ""), -1e-5) << "frame " << frame;
  }
}

TEST_P(EveryMotion, MovesSmoothly) {
  double fastest = 0.0;
  for (int frame = 1; frame < trajectories_.FrameCount(); ++frame) {
    for (int m = 0; m < trajectories_.MarkerCount(); ++m) {
      const double speed =
          (trajectories_.At(frame, m).p_in_world - trajectories_.At(frame - 1, m).p_in_world).norm() *
          options_.rate_hz;
      fastest = std::max(fastest, speed);
    }
  }
  EXPECT_LT(fastest, 10.0);
}

INSTANTIATE_TEST_SUITE_P(
    ProceduralMotion, EveryMotion,
    testing::Values(Case("tpose", MotionKind::kTPose, 24), Case("rom", MotionKind::kRangeOfMotion, 3600),
                    Case("walk", MotionKind::kWalk, 600), Case("jog", MotionKind::kJog, 600),
                    Case("jump", MotionKind::kJump, 480),
                    Case("walk_short_slow", MotionKind::kWalk, 480, 1.5, 0.5),
                    Case("walk_tall_fast", MotionKind::kWalk, 480, 2.0, 1.8),
                    Case("jog_short_slow", MotionKind::kJog, 480, 1.5, 1.6),
                    Case("jog_tall_fast", MotionKind::kJog, 480, 2.0, 3.5, 2.5),
                    Case("jump_tall", MotionKind::kJump, 240, 2.0)),
    CaseName);

// ---------------------------------------------------------------------------
// Each motion's own shape.

TEST(TPoseMotion, IsTheReferencePoseStandingAtTheOrigin) {
  const Subject subject = MakeCmu41Subject();
  const core::Motion motion = MakeProceduralMotion(subject, Options(MotionKind::kTPose, 5));
  const core::Pose reference = core::Pose::Reference(subject.skeleton);
  for (const core::Pose& pose : motion.frames) {
    EXPECT_EQ(pose.local_translations, reference.local_translations);
    for (const Eigen::Quaterniond& rotation : pose.local_rotations) EXPECT_EQ(rotation.coeffs(), Eigen::Quaterniond::Identity().coeffs());
  }
  const PosedSubject posed = PoseSubject(subject, motion.frames.front());
  EXPECT_NEAR(LowestPoint(posed, subject, "LeftToe"), 0.0, 1e-12);
  EXPECT_NEAR(posed.world_from_joint[0].translation.head<2>().norm(), 0.0, 1e-12);
}

TEST(RangeOfMotion, TakesEveryJointThroughMostOfItsRange) {
  const Subject subject = MakeCmu41Subject();
  const core::Motion motion = MakeProceduralMotion(subject, Options(MotionKind::kRangeOfMotion, 3600));
  const core::Skeleton& skeleton = subject.skeleton;
  int checked = 0;
  for (int j = 0; j < skeleton.JointCount(); ++j) {
    const core::Joint& joint = skeleton.joint(j);
    if (!joint.limits.enabled) continue;
    const int count = JointAngleCount(joint.type);
    Eigen::Vector3d low = Eigen::Vector3d::Constant(1e9);
    Eigen::Vector3d high = Eigen::Vector3d::Constant(-1e9);
    for (const core::Pose& pose : motion.frames) {
      const Eigen::Vector3d angles = JointAnglesFromRotation(joint, pose.local_rotations[j]);
      low = low.cwiseMin(angles);
      high = high.cwiseMax(angles);
    }
    double best = 0.0;
    for (int i = 0; i < count; ++i) {
      best = std::max(best, (high[i] - low[i]) / (joint.limits.max_rad[i] - joint.limits.min_rad[i]));
    }
    EXPECT_GE(best, 0.7) << joint.name;
    ++checked;
  }
  EXPECT_EQ(checked, 22);
  // It starts and ends in the T-pose, standing still at the origin.
  for (const core::Pose* pose : {&motion.frames.front(), &motion.frames.back()}) {
    for (int j = 1; j < skeleton.JointCount(); ++j) {
      EXPECT_LT(pose->local_rotations[j].angularDistance(Eigen::Quaterniond::Identity()), 1e-9) << skeleton.joint(j).name;
    }
  }
  for (const core::Pose& pose : motion.frames) {
    EXPECT_EQ(pose.local_translations[0], skeleton.joint(0).offset_in_parent);
  }
}

// Runs of frames in which a foot is flat on the floor (heel and fifth
// metatarsal markers at their standing heights, within 0.5 mm).
struct FlatRun {
  int first;
  int last;
};

std::vector<FlatRun> FlatRuns(const Subject& subject, const core::MarkerTrajectories& trajectories,
                              const std::string& side) {
  const PosedSubject rest = PoseSubject(subject, core::Pose::Reference(subject.skeleton));
  const int heel = trajectories.FindMarker(side + "HEE");
  const int ball = trajectories.FindMarker(side + "MT5");
  const double heel_z = rest.markers_in_world[subject.marker_set.Find(side + "HEE")].z();
  const double ball_z = rest.markers_in_world[subject.marker_set.Find(side + "MT5")].z();
  std::vector<FlatRun> runs;
  int first = -1;
  for (int frame = 0; frame <= trajectories.FrameCount(); ++frame) {
    const bool flat = frame < trajectories.FrameCount() &&
                      std::abs(trajectories.At(frame, heel).p_in_world.z() - heel_z) < 5e-4 &&
                      std::abs(trajectories.At(frame, ball).p_in_world.z() - ball_z) < 5e-4;
    if (flat && first < 0) first = frame;
    if (!flat && first >= 0) {
      runs.push_back({first, frame - 1});
      first = -1;
    }
  }
  return runs;
}

class Gait : public testing::TestWithParam<MotionCase> {};

TEST_P(Gait, FeetDoNotSlideWhileFlatOnTheFloor) {
  const Subject subject = MakeCmu41Subject({GetParam().height_m});
  ProceduralMotionOptions options = Options(GetParam().kind, GetParam().frame_count);
  options.speed_m_per_s = GetParam().speed_m_per_s;
  options.path_radius_m = GetParam().path_radius_m;
  const core::MarkerTrajectories trajectories =
      MarkerTrajectoriesFromMotion(subject, MakeProceduralMotion(subject, options));
  for (const std::string side : {"L", "R"}) {
    const std::vector<FlatRun> runs = FlatRuns(subject, trajectories, side);
    int long_runs = 0;
    for (const FlatRun& run : runs) {
      long_runs += run.last - run.first >= 5;
      for (const std::string marker : {"HEE", "MT5", "TOE"}) {
        const int index = trajectories.FindMarker(side + marker);
        for (int frame = run.first; frame <= run.last; ++frame) {
          EXPECT_LT((trajectories.At(frame, index).p_in_world - trajectories.At(run.first, index).p_in_world).norm(),
                    1e-3)
              << side << marker << " slides at frame " << frame;
        }
      }
    }
    EXPECT_GE(long_runs, 3) << side;  // 600 frames hold several steps per foot
  }
}

INSTANTIATE_TEST_SUITE_P(ProceduralMotion, Gait,
                         testing::Values(Case("walk", MotionKind::kWalk, 600),
                                         Case("jog", MotionKind::kJog, 600),
                                         Case("walk_short_slow", MotionKind::kWalk, 600, 1.5, 0.5),
                                         Case("jog_tall_fast", MotionKind::kJog, 600, 2.0, 3.5, 2.5)),
                         CaseName);

TEST(WalkMotion, GoesRoundTheCircleFacingAlongIt) {
  const Subject subject = MakeCmu41Subject();
  ProceduralMotionOptions options = Options(MotionKind::kWalk, 600);
  options.path_radius_m = 1.5;
  const core::Motion motion = MakeProceduralMotion(subject, options);
  double travelled = 0.0;
  Eigen::Vector2d previous = Eigen::Vector2d::Zero();
  for (int frame = 0; frame < motion.FrameCount(); ++frame) {
    const core::Pose& pose = motion.frames[frame];
    const Eigen::Vector2d pelvis = pose.local_translations[0].head<2>();
    EXPECT_NEAR(pelvis.norm(), 1.5, 0.05) << frame;
    const Eigen::Vector2d tangent(-pelvis.y(), pelvis.x());  // anticlockwise
    const Eigen::Vector3d facing = pose.local_rotations[0] * Eigen::Vector3d(0.0, -1.0, 0.0);
    EXPECT_GT(facing.head<2>().normalized().dot(tangent.normalized()), std::cos(10.0 * kPi / 180.0)) << frame;
    if (frame > 0) travelled += (pelvis - previous).norm();
    previous = pelvis;
  }
  EXPECT_NEAR(travelled / ((motion.FrameCount() - 1) / options.rate_hz), kDefaultWalkSpeedMPerS, 0.05);
  EXPECT_NEAR(motion.frames.front().local_translations[0].x(), 1.5, 0.05);
}

// Walking always has a foot on the floor; jogging has moments with none.
TEST(GaitMotion, WalkingHasSupportJoggingHasFlight) {
  const Subject subject = MakeCmu41Subject();
  for (const MotionKind kind : {MotionKind::kWalk, MotionKind::kJog}) {
    const core::Motion motion = MakeProceduralMotion(subject, Options(kind, 240));
    int flight_frames = 0;
    for (const core::Pose& pose : motion.frames) {
      const PosedSubject posed = PoseSubject(subject, pose);
      const double lowest = std::min(LowestPoint(posed, subject, "Left"), LowestPoint(posed, subject, "Right"));
      flight_frames += lowest > 0.002;
    }
    if (kind == MotionKind::kWalk) {
      EXPECT_EQ(flight_frames, 0);
    } else {
      EXPECT_GT(flight_frames, 15);  // about 0.08 s per step
    }
  }
}

TEST(JumpMotion, CrouchesFliesAboutThirtyCentimetresAndLandsInPlace) {
  const Subject subject = MakeCmu41Subject();
  const core::Motion motion = MakeProceduralMotion(subject, Options(MotionKind::kJump, 240));
  const double standing = subject.skeleton.joint(0).offset_in_parent.z();
  double lowest_pelvis = 1e9;
  double highest_feet = -1e9;
  for (const core::Pose& pose : motion.frames) {
    const Eigen::Vector3d& pelvis = pose.local_translations[0];
    EXPECT_LT(pelvis.head<2>().norm(), 0.2);
    lowest_pelvis = std::min(lowest_pelvis, pelvis.z());
    const PosedSubject posed = PoseSubject(subject, pose);
    highest_feet = std::max(highest_feet, std::min(LowestPoint(posed, subject, "Left"), LowestPoint(posed, subject, "Right")));
  }
  EXPECT_LT(lowest_pelvis, standing - 0.15);
  EXPECT_NEAR(highest_feet, 0.3, 0.05);
  // The cycle ends standing where it began.
  EXPECT_LT((motion.frames.front().local_translations[0] - motion.frames.back().local_translations[0]).norm(), 0.01);
}

}  // namespace
}  // namespace opticap::synthetic
