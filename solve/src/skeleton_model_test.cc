#include "opticap/solve/skeleton_model.h"

#include <numbers>

#include <gtest/gtest.h>

#include "opticap/core/body_template.h"
#include "opticap/core/error.h"
#include "opticap/core/forward_kinematics.h"
#include "opticap/solve/skeleton_data.h"

namespace opticap::solve {
namespace {

// Parameters of a random pose: rotations anywhere, angles within ±80°.
std::vector<double> RandomParameters(const SkeletonModel& model, unsigned seed) {
  std::srand(seed);
  const auto uniform = [] { return 2.0 * std::rand() / RAND_MAX - 1.0; };
  std::vector<double> parameters = model.ReferenceParameters();
  for (const ModelJoint& joint : model.joints()) {
    double* block = parameters.data() + joint.first_parameter;
    const auto random_quaternion = [&](double* wxyz) {
      Eigen::Quaterniond q(uniform(), uniform(), uniform(), uniform());
      q.normalize();
      wxyz[0] = q.w(), wxyz[1] = q.x(), wxyz[2] = q.y(), wxyz[3] = q.z();
    };
    switch (joint.joint.type) {
      case core::JointType::kFreeRoot:
        for (int i = 0; i < 3; ++i) block[i] = uniform();
        random_quaternion(block + 3);
        break;
      case core::JointType::kBall:
        random_quaternion(block);
        break;
      default:
        for (int i = 0; i < joint.parameter_count; ++i) block[i] = 1.4 * uniform();
    }
  }
  return parameters;
}

TEST(SkeletonModelTest, LaysOutOneBlockPerJointByItsType) {
  const core::BodyTemplate body = core::BuiltInBodyTemplate("cmu41");
  const SkeletonModel model(body);
  int parameters = 0, tangents = 0;
  for (const ModelJoint& joint : model.joints()) {
    EXPECT_EQ(joint.first_parameter, parameters) << joint.joint.name;
    parameters += joint.parameter_count;
    tangents += joint.tangent_count;
  }
  EXPECT_EQ(model.ParameterCount(), parameters);
  EXPECT_EQ(model.TangentCount(), tangents);
  const auto joint = [&](const char* name) { return model.joint(body.skeleton.FindJoint(name)); };
  EXPECT_EQ(joint("Hips").parameter_count, 7);
  EXPECT_EQ(joint("Hips").tangent_count, 6);
  EXPECT_EQ(joint("LeftUpLeg").parameter_count, 4);
  EXPECT_EQ(joint("LeftUpLeg").tangent_count, 3);
  EXPECT_EQ(joint("LeftFoot").parameter_count, 2);
  EXPECT_EQ(joint("LeftLeg").parameter_count, 1);
  EXPECT_EQ(joint("LeftToeBase/EndSite").parameter_count, 0);
  EXPECT_EQ(joint("LeftForeArm").parameter_count, 2);
  // 41 markers on a skeleton of 1 root, 12 ball, 6 universal and 4 hinge joints.
  EXPECT_EQ(model.ParameterCount(), 7 + 12 * 4 + 6 * 2 + 4);
  EXPECT_EQ(model.TangentCount(), 6 + 12 * 3 + 6 * 2 + 4);
  EXPECT_EQ(model.MarkerCount(), 41);
  // The hand moves with the whole arm and trunk below it; the end site adds nothing.
  std::vector<std::string> chain;
  for (int index : joint("LeftHand/EndSite").moving_chain) chain.push_back(model.joint(index).joint.name);
  EXPECT_EQ(chain, (std::vector<std::string>{"Hips", "LowerBack", "Spine", "Spine1", "LeftShoulder", "LeftArm",
                                             "LeftForeArm", "LeftHand"}));
}

TEST(SkeletonModelTest, ForwardKinematicsAgreesWithCore) {
  const core::BodyTemplate body = core::BuiltInBodyTemplate("cmu41");
  const SkeletonModel model(body);
  SkeletonData data(model);
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const std::vector<double> parameters = RandomParameters(model, seed);
    ForwardKinematics(model, parameters, data);
    const core::WorldPose world = core::ForwardKinematics(body.skeleton, model.PoseFromParameters(parameters));
    for (int j = 0; j < model.JointCount(); ++j) {
      EXPECT_LT((world.joint_in_world[j] - data.joint_in_world[j]).norm(), 1e-12);
      EXPECT_LT(world.world_from_joint[j].angularDistance(data.world_from_joint[j]), 1e-12);
    }
    for (int m = 0; m < model.MarkerCount(); ++m) {
      const core::MarkerAttachment& marker = model.marker(m);
      const Eigen::Vector3d expected =
          world.joint_in_world[marker.joint] + world.world_from_joint[marker.joint] * marker.offset_in_joint;
      EXPECT_LT((expected - data.marker_in_world[m]).norm(), 1e-12);
    }
  }
}

TEST(SkeletonModelTest, ParametersComeBackFromTheirPose) {
  const SkeletonModel model(core::BuiltInBodyTemplate("cmu41"));
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const std::vector<double> parameters = RandomParameters(model, seed);
    const std::vector<double> back = model.ParametersFromPose(model.PoseFromParameters(parameters));
    ASSERT_EQ(back.size(), parameters.size());
    const core::Pose a = model.PoseFromParameters(parameters);
    const core::Pose b = model.PoseFromParameters(back);
    for (int j = 0; j < model.JointCount(); ++j) {
      EXPECT_LT(a.local_rotations[j].angularDistance(b.local_rotations[j]), 1e-9) << model.joint(j).joint.name;
      EXPECT_LT((a.local_translations[j] - b.local_translations[j]).norm(), 1e-12);
    }
  }
  const std::vector<double> reference = model.ReferenceParameters();
  const core::Pose pose = model.PoseFromParameters(reference);
  for (const Eigen::Quaterniond& rotation : pose.local_rotations) EXPECT_LT(rotation.angularDistance(Eigen::Quaterniond::Identity()), 1e-15);
}

TEST(SkeletonModelTest, ProjectsARotationOntoWhatAJointFrees) {
  core::Joint hinge;
  hinge.type = core::JointType::kHinge;
  hinge.axis_a = Eigen::Vector3d(0.0, 0.6, 0.8);
  // A rotation about the axis and a small one about a normal of it: the twist stays.
  const Eigen::Quaterniond about_axis(Eigen::AngleAxisd(0.7, hinge.axis_a));
  const Eigen::Quaterniond off_axis(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX()));
  double angle = 0.0;
  SetJointRotation(hinge, about_axis, &angle);
  EXPECT_NEAR(angle, 0.7, 1e-12);
  SetJointRotation(hinge, about_axis * off_axis, &angle);
  EXPECT_NEAR(angle, 0.7, 1e-4);

  core::Joint universal;
  universal.type = core::JointType::kUniversal;
  universal.axis_a = Eigen::Vector3d::UnitX();
  universal.axis_b = Eigen::Vector3d::UnitY();
  double angles[2] = {0.0, 0.0};
  const Eigen::Quaterniond rotation = Eigen::Quaterniond(Eigen::AngleAxisd(-1.1, universal.axis_a)) *
                                      Eigen::Quaterniond(Eigen::AngleAxisd(0.4, universal.axis_b));
  SetJointRotation(universal, rotation, angles);
  EXPECT_NEAR(angles[0], -1.1, 1e-12);
  EXPECT_NEAR(angles[1], 0.4, 1e-12);
}

TEST(SkeletonModelTest, RejectsWhatItCannotSolve) {
  const core::BodyTemplate body = core::BuiltInBodyTemplate("cmu41");
  std::vector<core::Joint> joints = body.skeleton.joints();

  std::vector<core::Joint> ball_root = joints;
  ball_root[0].type = core::JointType::kBall;
  EXPECT_THROW(SkeletonModel(core::Skeleton(ball_root), body.marker_set), core::Error);

  std::vector<core::Joint> free_below = joints;
  free_below[1].type = core::JointType::kFreeRoot;
  EXPECT_THROW(SkeletonModel(core::Skeleton(free_below), body.marker_set), core::Error);

  std::vector<core::Joint> two_roots = joints;
  core::Joint second = joints[0];
  second.name = "SecondRoot";
  two_roots.push_back(second);
  EXPECT_THROW(SkeletonModel(core::Skeleton(two_roots), body.marker_set), core::Error);

  core::MarkerSet bad_joint = body.marker_set;
  bad_joint.markers[0].joint = static_cast<int>(joints.size());
  EXPECT_THROW(SkeletonModel(body.skeleton, bad_joint), core::Error);

  core::MarkerSet bad_weight = body.marker_set;
  bad_weight.markers[3].weight = std::numeric_limits<double>::quiet_NaN();
  try {
    SkeletonModel model(body.skeleton, bad_weight);
    FAIL() << "a NaN weight was accepted";
  } catch (const core::Error& error) {
    EXPECT_NE(std::string(error.what()).find(body.marker_set.markers[3].name), std::string::npos) << error.what();
  }

  const SkeletonModel model(body);
  EXPECT_THROW(model.PoseFromParameters(std::vector<double>(3, 0.0)), core::Error);
  SkeletonData data(model);
  EXPECT_THROW(ForwardKinematics(model, std::vector<double>(3, 0.0), data), core::Error);
}

}  // namespace
}  // namespace opticap::solve
