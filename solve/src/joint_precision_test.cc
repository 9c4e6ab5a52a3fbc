#include "opticap/solve/joint_precision.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "opticap/core/body_template.h"
#include "opticap/core/error.h"
#include "opticap/solve/marker_binding.h"
#include "opticap/solve/pose_solver.h"
#include "opticap/solve/skeleton_data.h"
#include "solve_test_support.h"

namespace opticap::solve {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kNoiseM = 0.001;
constexpr int kFrame = 60;

struct Subject {
  SyntheticTake take = MakeSyntheticTake(core::BuiltInBodyTemplate("cmu41"), {synthetic::MotionKind::kWalk, 120});
  SkeletonModel model{take.subject};
  std::vector<double> parameters = model.ParametersFromPose(take.truth.frames[kFrame]);
  std::vector<std::uint8_t> all_seen = std::vector<std::uint8_t>(model.MarkerCount(), 1);
  int Joint(const char* name) const { return take.subject.skeleton.FindJoint(name); }
};

TEST(JointPrecisionTest, BoundsWhatTheMarkersFixAndNotWhatTheyCannot) {
  const Subject subject;
  const std::vector<JointPrecision> precision =
      JointPrecisionOf(subject.model, subject.parameters, subject.all_seen, kNoiseM);
  for (int j = 0; j < subject.model.JointCount(); ++j) {
    std::printf("  %-22s position %8.2f mm   orientation %8.2f deg\n", subject.model.joint(j).joint.name.c_str(),
                precision[j].position_sigma_m * 1e3, precision[j].orientation_sigma_rad / kDeg);
  }
  const auto at = [&](const char* name) { return precision[subject.Joint(name)]; };
  // Well fixed: the pelvis by four markers, a thigh, a forearm by three.
  EXPECT_LT(at("Hips").position_sigma_m, 0.001);
  EXPECT_LT(at("LeftLeg").position_sigma_m, 0.0015);
  EXPECT_LT(at("LeftForeArm").orientation_sigma_rad, 1.0 * kDeg);
  // Poorly fixed: where the spine bends between two marker-less joints, and
  // a clavicle, which one marker (LSHO) turns.
  EXPECT_GT(at("Spine").position_sigma_m, 0.003);
  EXPECT_GT(at("LeftShoulder").orientation_sigma_rad, 1.5 * kDeg);
  // Not fixed: how the head's turn is shared among Neck, Neck1 and Head.
  EXPECT_TRUE(std::isinf(at("Neck1").position_sigma_m));
  EXPECT_FALSE(std::isinf(at("Head").orientation_sigma_rad));
}

TEST(JointPrecisionTest, TheSolverReachesTheBoundWhereTheMarkersFixTheJoint) {
  const Subject subject;
  const std::vector<JointPrecision> precision =
      JointPrecisionOf(subject.model, subject.parameters, subject.all_seen, kNoiseM);
  IkOptions options;
  options.rest_m_per_rad = 0.0;
  options.limit_m_per_rad = 0.0;
  options.smoothness_m_per_rad = 0.0;
  options.smoothness_m_per_m = 0.0;
  PoseSolver solver(subject.model, options);
  const MarkerBinding binding = BindMarkers(subject.model, subject.take.markers);
  FrameMarkers exact(subject.model.MarkerCount());
  FrameMarkersOf(subject.take.markers, binding, kFrame, exact);
  SkeletonData truth(subject.model), solved(subject.model);
  ForwardKinematics(subject.model, subject.parameters, truth);
  std::mt19937 random(11);
  std::normal_distribution<double> noise(0.0, kNoiseM);
  const std::vector<int> joints = {subject.Joint("Hips"), subject.Joint("LeftLeg"), subject.Joint("RightForeArm")};
  std::vector<Eigen::Matrix3d> position_scatter(joints.size(), Eigen::Matrix3d::Zero());
  constexpr int kTrials = 200;
  std::vector<double> parameters;
  for (int trial = 0; trial < kTrials; ++trial) {
    FrameMarkers noisy = exact;
    for (Eigen::Vector3d& p : noisy.marker_in_world) p += Eigen::Vector3d(noise(random), noise(random), noise(random));
    parameters = subject.parameters;
    solver.Solve(noisy, /*warm_start=*/true, parameters);  // from the truth: the basin, not the start, is tested
    ForwardKinematics(subject.model, parameters, solved);
    for (std::size_t k = 0; k < joints.size(); ++k) {
      const Eigen::Vector3d error = solved.joint_in_world[joints[k]] - truth.joint_in_world[joints[k]];
      position_scatter[k] += error * error.transpose() / kTrials;
    }
  }
  for (std::size_t k = 0; k < joints.size(); ++k) {
    const double empirical =
        std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(position_scatter[k]).eigenvalues().maxCoeff());
    const double bound = precision[joints[k]].position_sigma_m;
    std::printf("  %-14s position sigma: solver %.3f mm, bound %.3f mm\n",
                subject.model.joint(joints[k]).joint.name.c_str(), empirical * 1e3, bound * 1e3);
    EXPECT_GT(empirical, 0.75 * bound);
    EXPECT_LT(empirical, 1.3 * bound);
  }
}

TEST(JointPrecisionTest, AMissingMarkerFreesItsSegmentAndNoNoiseFixesTheRest) {
  const Subject subject;
  std::vector<std::uint8_t> seen = subject.all_seen;
  for (int m = 0; m < subject.model.MarkerCount(); ++m) {
    if (subject.model.marker(m).name == "LFIN") seen[m] = 0;  // the hand's only marker
  }
  const std::vector<JointPrecision> without_finger = JointPrecisionOf(subject.model, subject.parameters, seen, kNoiseM);
  EXPECT_TRUE(std::isinf(without_finger[subject.Joint("LeftHand")].orientation_sigma_rad));
  EXPECT_FALSE(std::isinf(without_finger[subject.Joint("LeftHand")].position_sigma_m));  // the wrist, on the forearm
  const std::vector<JointPrecision> exact = JointPrecisionOf(subject.model, subject.parameters, subject.all_seen, 0.0);
  EXPECT_EQ(exact[subject.Joint("Hips")].position_sigma_m, 0.0);
  EXPECT_THROW(JointPrecisionOf(subject.model, {1.0, 2.0}, subject.all_seen, kNoiseM), core::Error);
  EXPECT_THROW(JointPrecisionOf(subject.model, subject.parameters, subject.all_seen, -1.0), core::Error);
}

}  // namespace
}  // namespace opticap::solve
