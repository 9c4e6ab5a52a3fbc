#include "opticap/solve/subject_calibration.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "opticap/core/body_template.h"
#include "opticap/core/error.h"
#include "opticap/core/forward_kinematics.h"
#include "opticap/core/rotation_fit.h"
#include "opticap/solve/subject_scale.h"
#include "opticap/synthetic/procedural_motion.h"
#include "opticap/synthetic/seeded_random.h"
#include "opticap/synthetic/subject_pose.h"

namespace opticap::solve {
namespace {

// A performer unlike the template: 1.68 m tall, with longer thighs and upper
// arms, shorter shanks and forearms, wider hips (both sides alike), and
// every marker up to about a centimetre from where the template puts it.
core::BodyTemplate PerformerUnlikeTheTemplate() {
  const core::BodyTemplate base = core::BuiltInBodyTemplate("cmu41", {1.68});
  const std::map<std::string, double> bone_factors = {
      {"LeftLeg", 1.05},     {"RightLeg", 1.05},      // thigh
      {"LeftFoot", 0.96},    {"RightFoot", 0.96},     // shank
      {"LeftUpLeg", 1.08},   {"RightUpLeg", 1.08},    // hip width
      {"LeftForeArm", 1.05}, {"RightForeArm", 1.05},  // upper arm
      {"LeftHand", 0.95},    {"RightHand", 0.95},     // forearm
      {"Spine1", 1.04},
  };
  std::vector<core::Joint> joints = base.skeleton.joints();
  for (core::Joint& joint : joints) {
    const auto factor = bone_factors.find(joint.name);
    if (factor != bone_factors.end()) joint.offset_in_parent *= factor->second;
  }
  core::BodyTemplate performer = base;
  performer.skeleton = core::Skeleton(joints);
  synthetic::SeededRandom random(5);
  for (core::MarkerAttachment& marker : performer.marker_set.markers) {
    for (int axis = 0; axis < 3; ++axis) marker.offset_in_joint[axis] += random.Normal(0.0, 0.005);
  }
  return performer;
}

core::MarkerTrajectories RangeOfMotion(const core::BodyTemplate& performer, int frames) {
  synthetic::ProceduralMotionOptions motion;
  motion.kind = synthetic::MotionKind::kRangeOfMotion;
  motion.frame_count = frames;
  return synthetic::MarkerTrajectoriesFromMotion(performer, synthetic::MakeProceduralMotion(performer, motion));
}

// Distances between joint centres in the reference pose that do not depend on
// where a root or hinge puts its origin: the bones of the limbs, hip and
// shoulder width.
std::map<std::string, double> BoneLengths(const core::Skeleton& skeleton) {
  const core::WorldPose world = core::ForwardKinematics(skeleton, core::Pose::Reference(skeleton));
  const auto distance = [&](const char* a, const char* b) {
    return (world.joint_in_world[skeleton.FindJoint(a)] - world.joint_in_world[skeleton.FindJoint(b)]).norm();
  };
  std::map<std::string, double> lengths = {{"hip width", distance("LeftUpLeg", "RightUpLeg")},
                                           {"shoulder width", distance("LeftArm", "RightArm")}};
  for (const std::string side : {"Left", "Right"}) {
    const auto joint = [&side](const char* name) { return side + name; };
    lengths[side + " thigh"] = distance(joint("UpLeg").c_str(), joint("Leg").c_str());
    lengths[side + " shank"] = distance(joint("Leg").c_str(), joint("Foot").c_str());
    lengths[side + " foot"] = distance(joint("Foot").c_str(), joint("ToeBase").c_str());
    lengths[side + " upper arm"] = distance(joint("Arm").c_str(), joint("ForeArm").c_str());
    lengths[side + " forearm"] = distance(joint("ForeArm").c_str(), joint("Hand").c_str());
  }
  return lengths;
}

// The points less their centroid.
std::vector<Eigen::Vector3d> Centred(std::vector<Eigen::Vector3d> points) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& point : points) centroid += point;
  centroid /= static_cast<double>(points.size());
  for (Eigen::Vector3d& point : points) point -= centroid;
  return points;
}

Eigen::Vector3d HipMiddle(const core::Skeleton& skeleton) {
  return 0.5 * (skeleton.joint(skeleton.FindJoint("LeftUpLeg")).offset_in_parent +
                skeleton.joint(skeleton.FindJoint("RightUpLeg")).offset_in_parent);
}

TEST(SubjectCalibrationTest, RecoversBonesAndMarkerOffsetsFromARangeOfMotion) {
  const core::BodyTemplate performer = PerformerUnlikeTheTemplate();
  const core::MarkerTrajectories take = RangeOfMotion(performer, 1200);
  const SubjectCalibration calibration =
      CalibrateSubject(core::BuiltInBodyTemplate("cmu41"), take, {{0, take.FrameCount() - 1}}, {});
  const SubjectCalibrationReport& report = calibration.report;
  std::printf("scale %.4f, %d frames, residual RMS %.2f -> %.3f mm (max %.3f mm), %d iterations, %.2f s\n",
              report.scale, report.frames_used, report.rms_before_m * 1e3, report.rms_after_m * 1e3,
              report.max_after_m * 1e3, report.iterations, report.seconds);
  EXPECT_TRUE(report.converged);

  const std::map<std::string, double> truth = BoneLengths(performer.skeleton);
  const std::map<std::string, double> calibrated = BoneLengths(calibration.subject.skeleton);
  double worst_bone_m = 0.0;
  for (const auto& [bone, length] : truth) {
    const double error = std::abs(calibrated.at(bone) - length);
    std::printf("  %-16s true %.1f mm, calibrated %.1f mm (%+.2f)\n", bone.c_str(), length * 1e3,
                calibrated.at(bone) * 1e3, (calibrated.at(bone) - length) * 1e3);
    worst_bone_m = std::max(worst_bone_m, error);
  }
  EXPECT_LT(worst_bone_m, 0.002);
  for (const BoneLengthChange& bone : report.bones) EXPECT_FALSE(bone.at_range_end) << bone.joint;

  // Marker offsets in their joints, each segment's turned first by the
  // rotation about its origin that best lays its markers and child joints
  // onto the truth's: a segment's frame may turn about its long axis (a
  // clavicle, the spine), and a head's or a hand's frame carries markers
  // only; no observation says how such a frame is turned, and the priors
  // keep it where the template has it. The pelvis's markers from the middle
  // of the hip joints, since where the root's origin lies is the priors'
  // choice too.
  // The trunk, head and hand segments (Spine, Spine1, Head, *Hand) are
  // scored apart (docs/ACCURACY.md). The take does not tell where their
  // origins lie among their markers: Spine, Spine1 and Head hang between
  // joints that carry no marker (LowerBack, Neck, Neck1), whose turns move
  // the origin about without moving a marker, and a hand's one marker says
  // little of which way its frame is turned. The calibrated subject fits
  // the take to 0.02 mm RMS with STRN 6 mm from the truth in its joint. The
  // priors keep those origins where the template has them, so the markers'
  // offsets from the template there stay in the offsets. What the markers
  // do fix is scored instead: the shape of each such segment's markers
  // (rotation and translation removed), and how far a hand's marker lies
  // from the wrist.
  double worst_marker_m = 0.0, worst_unaligned_m = 0.0, worst_trunk_m = 0.0;
  double worst_shape_m = 0.0, worst_reach_m = 0.0;
  std::string worst_marker, worst_trunk_marker;
  const auto in_trunk = [&performer](int joint) {
    const std::string& name = performer.skeleton.joint(joint).name;
    return name == "Spine" || name == "Spine1" || name == "Head" || name == "LeftHand" || name == "RightHand";
  };
  const core::Skeleton& found_skeleton = calibration.subject.skeleton;
  const Eigen::Vector3d hip_shift = HipMiddle(found_skeleton) - HipMiddle(performer.skeleton);
  for (int joint = 0; joint < found_skeleton.JointCount(); ++joint) {
    std::vector<Eigen::Vector3d> truth_points, found_points;
    std::vector<int> markers;
    for (std::size_t m = 0; m < performer.marker_set.markers.size(); ++m) {
      if (performer.marker_set.markers[m].joint != joint) continue;
      markers.push_back(static_cast<int>(m));
      truth_points.push_back(performer.marker_set.markers[m].offset_in_joint);
      found_points.push_back(calibration.subject.marker_set.markers[m].offset_in_joint - (joint == 0 ? hip_shift : Eigen::Vector3d::Zero()));
    }
    if (markers.empty()) continue;
    for (const int child : found_skeleton.Children(joint)) {
      truth_points.push_back(performer.skeleton.joint(child).offset_in_parent);
      found_points.push_back(found_skeleton.joint(child).offset_in_parent - (joint == 0 ? hip_shift : Eigen::Vector3d::Zero()));
    }
    const Eigen::Matrix3d truth_from_found = joint == 0 ? Eigen::Matrix3d::Identity()
                                                        : core::RotationFit(found_points, truth_points).toRotationMatrix();
    if (in_trunk(joint)) {
      const std::size_t count = markers.size();
      if (count == 1) {
        worst_reach_m = std::max(worst_reach_m, std::abs(found_points[0].norm() - truth_points[0].norm()));
      } else {
        const std::vector<Eigen::Vector3d> truth_shape = Centred({truth_points.begin(), truth_points.begin() + count});
        const std::vector<Eigen::Vector3d> found_shape = Centred({found_points.begin(), found_points.begin() + count});
        const Eigen::Quaterniond turn = core::RotationFit(found_shape, truth_shape);
        for (std::size_t i = 0; i < count; ++i) {
          worst_shape_m = std::max(worst_shape_m, (turn * found_shape[i] - truth_shape[i]).norm());
        }
      }
    }
    for (std::size_t i = 0; i < markers.size(); ++i) {
      const double unaligned = (found_points[i] - truth_points[i]).norm();
      const double error = (truth_from_found * found_points[i] - truth_points[i]).norm();
      worst_unaligned_m = std::max(worst_unaligned_m, unaligned);
      if (in_trunk(joint)) {
        if (error > worst_trunk_m) {
          worst_trunk_m = error;
          worst_trunk_marker = performer.marker_set.markers[markers[i]].name;
        }
      } else if (error > worst_marker_m) {
        worst_marker_m = error;
        worst_marker = performer.marker_set.markers[markers[i]].name;
      }
    }
  }
  std::printf(
      "worst marker offset error: legs, arms and pelvis %.2f mm (%s), trunk, head and hands %.2f mm (%s); %.2f mm before "
      "turning the frames\n",
      worst_marker_m * 1e3, worst_marker.c_str(), worst_trunk_m * 1e3, worst_trunk_marker.c_str(),
      worst_unaligned_m * 1e3);
  std::printf("trunk, head and hands, what the markers fix: shape of a segment's markers %.4f mm, a hand marker's "
              "distance from the wrist %.2f mm\n",
              worst_shape_m * 1e3, worst_reach_m * 1e3);
  EXPECT_LT(worst_marker_m, 0.003);
  EXPECT_LT(worst_shape_m, 0.001);
  EXPECT_LT(worst_reach_m, 0.001);
  EXPECT_LT(report.rms_after_m, 0.5e-3);
}

// Feet half as long again as the template's: the calibration stops them at
// the end of their plausible range and says so, and leaves every other bone
// within it.
TEST(SubjectCalibrationTest, KeepsBonesWithinTheirPlausibleRange) {
  core::BodyTemplate performer = core::BuiltInBodyTemplate("cmu41", {1.68});
  std::vector<core::Joint> joints = performer.skeleton.joints();
  for (core::Joint& joint : joints) {
    if (joint.name == "LeftToeBase" || joint.name == "RightToeBase") joint.offset_in_parent *= 1.5;
  }
  performer.skeleton = core::Skeleton(joints);
  const core::MarkerTrajectories take = RangeOfMotion(performer, 400);
  SubjectCalibrationOptions options;
  const SubjectCalibration calibration =
      CalibrateSubject(core::BuiltInBodyTemplate("cmu41"), take, {{0, take.FrameCount() - 1}}, options);
  for (const BoneLengthChange& bone : calibration.report.bones) {
    const bool foot = bone.joint == "LeftToeBase" || bone.joint == "RightToeBase";
    std::printf("  %-14s template %.1f mm, calibrated %.1f mm%s\n", bone.joint.c_str(), bone.template_m * 1e3,
                bone.subject_m * 1e3, bone.at_range_end ? ", at the end of its range" : "");
    EXPECT_EQ(bone.at_range_end, foot) << bone.joint;
    EXPECT_LE(std::abs(bone.subject_m - bone.template_m), options.bone_length_range * bone.template_m + 5e-4)
        << bone.joint;
    if (foot) {
      EXPECT_NEAR(bone.subject_m, (1.0 + options.bone_length_range) * bone.template_m, 5e-4) << bone.joint;
    }
  }

  options.bone_length_range = 0.0;
  EXPECT_THROW(CalibrateSubject(core::BuiltInBodyTemplate("cmu41"), take, {{0, 10}}, options), core::Error);
  options.bone_length_range = 1.0;
  EXPECT_THROW(CalibrateSubject(core::BuiltInBodyTemplate("cmu41"), take, {{0, 10}}, options), core::Error);
}

// A static trial and a range of motion from one take: the static frame is
// always among the calibration frames, the rest come from the range alone.
TEST(SubjectCalibrationTest, TakesAStaticFrameAndARangeOfMotionTogether) {
  const core::BodyTemplate performer = PerformerUnlikeTheTemplate();
  core::MarkerTrajectories take = RangeOfMotion(performer, 400);
  const core::BodyTemplate body = core::BuiltInBodyTemplate("cmu41");
  const SubjectCalibration calibration = CalibrateSubject(body, take, {{200, 399}, {0, 0}}, {});
  const std::vector<int>& frames = calibration.report.frames;
  EXPECT_EQ(static_cast<int>(frames.size()), calibration.report.frames_used);
  EXPECT_LE(calibration.report.frames_used, SubjectCalibrationOptions{}.max_frames);
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames.front(), 0);
  for (std::size_t i = 1; i < frames.size(); ++i) {
    EXPECT_GE(frames[i], 200);
    EXPECT_LE(frames[i], 399);
  }
  EXPECT_LT(calibration.report.rms_after_m, 0.5e-3);

  EXPECT_THROW(CalibrateSubject(body, take, {}, {}), core::Error);
  EXPECT_THROW(CalibrateSubject(body, take, {{0, 0}, {300, 200}}, {}), core::Error);
  EXPECT_THROW(CalibrateSubject(body, take, {{0, 400}}, {}), core::Error);
  // A static frame with too few markers is no static trial.
  for (int marker = 0; marker < take.MarkerCount(); ++marker) take.At(0, marker).state = core::SampleState::kMissing;
  try {
    CalibrateSubject(body, take, {{0, 0}, {200, 399}}, {});
    ADD_FAILURE() << "a static frame without markers calibrated";
  } catch (const core::Error& error) {
    EXPECT_NE(std::string(error.what()).find("static frame 1 has 0 of"), std::string::npos) << error.what();
  }
}

// A calibration cut short by its iteration limit says so, so that a user
// can tell a subject short of its best fit from one at it.
TEST(SubjectCalibrationTest, SaysWhenItStopsAtItsIterationLimit) {
  const core::MarkerTrajectories take = RangeOfMotion(PerformerUnlikeTheTemplate(), 100);
  const core::BodyTemplate body = core::BuiltInBodyTemplate("cmu41");
  SubjectCalibrationOptions options;
  options.max_iterations = 2;
  const SubjectCalibrationReport cut_short = CalibrateSubject(body, take, {{0, 99}}, options).report;
  EXPECT_FALSE(cut_short.converged);
  EXPECT_EQ(cut_short.iterations, 2);
  const SubjectCalibrationReport whole = CalibrateSubject(body, take, {{0, 99}}, {}).report;
  std::printf("2 iterations: residual RMS %.3f mm; converged after %d: %.3f mm\n", cut_short.rms_after_m * 1e3,
              whole.iterations, whole.rms_after_m * 1e3);
  EXPECT_TRUE(whole.converged);
  EXPECT_LT(whole.iterations, SubjectCalibrationOptions{}.max_iterations);
  EXPECT_LT(whole.rms_after_m, cut_short.rms_after_m);
  options.max_iterations = 0;
  EXPECT_THROW(CalibrateSubject(body, take, {{0, 99}}, options), core::Error);
}

TEST(SubjectCalibrationTest, ScaleOfATemplateOfTheWrongHeight) {
  const core::BodyTemplate performer = core::BuiltInBodyTemplate("cmu41", {1.60});
  const core::MarkerTrajectories take = RangeOfMotion(performer, 100);
  const core::BodyTemplate body = core::BuiltInBodyTemplate("cmu41");
  const SkeletonModel model(body);
  EXPECT_NEAR(EstimateSubjectScale(body, take, BindMarkers(model, take), {{0, 99}}), 1.60 / 1.75, 0.01);
  const core::BodyTemplate scaled = ScaledBodyTemplate(body, 1.60 / 1.75);
  EXPECT_NEAR(scaled.height_m, 1.60, 1e-12);
  EXPECT_THROW(ScaledBodyTemplate(body, 0.0), core::Error);
  EXPECT_THROW(EstimateSubjectScale(body, take, BindMarkers(model, take), {{50, 100}}), core::Error);
  EXPECT_THROW(EstimateSubjectScale(body, take, BindMarkers(model, take), {}), core::Error);
}

}  // namespace
}  // namespace opticap::solve
