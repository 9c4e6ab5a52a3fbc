// The solver's cost functions against numeric derivatives in each block's
// tangent, and the pieces they are made of.

#include <numbers>
#include <random>

#include <ceres/cost_function.h>
#include <gtest/gtest.h>

#include "joint_priors.h"
#include "marker_cost.h"
#include "opticap/core/body_template.h"
#include "opticap/core/euler.h"
#include "quaternion_tangent.h"

namespace opticap::solve {
namespace {

class CostGradientTest : public ::testing::Test {
 protected:
  CostGradientTest() : body_(core::BuiltInBodyTemplate("cmu41")), model_(body_) {
    input_.marker_in_world.assign(model_.MarkerCount(), Eigen::Vector3d(0.1, -0.2, 1.0));
    input_.marker_weight.assign(model_.MarkerCount(), 1.5);
    input_.smoothness_weight = 1.0;
  }

  // A random pose with angles well inside ±π/2.
  std::vector<double> RandomParameters() {
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    std::vector<double> parameters = model_.ReferenceParameters();
    for (double& value : parameters) value += 0.6 * uniform(random_);
    for (const ModelJoint& joint : model_.joints()) {
      const int type_offset = joint.joint.type == core::JointType::kFreeRoot ? 3 : 0;
      if (joint.joint.type == core::JointType::kFreeRoot || joint.joint.type == core::JointType::kBall) {
        Eigen::Map<Eigen::Vector4d> q(parameters.data() + joint.first_parameter + type_offset);
        q.normalize();
      }
    }
    return parameters;
  }

  // Each block's Jacobian in its tangent (the ambient one times the
  // manifold's PlusJacobian, as the solver uses it) against central
  // differences through the manifold's Plus.
  void ExpectGradientsMatch(const ceres::CostFunction& cost, const std::vector<double*>& blocks, const char* what) {
    const int residual_count = cost.num_residuals();
    const std::vector<int32_t>& sizes = cost.parameter_block_sizes();
    std::vector<std::vector<double>> jacobian_storage;
    std::vector<double*> jacobians;
    for (int32_t size : sizes) {
      jacobian_storage.emplace_back(residual_count * size);
      jacobians.push_back(jacobian_storage.back().data());
    }
    std::vector<double> residuals(residual_count), high(residual_count), low(residual_count);
    ASSERT_TRUE(cost.Evaluate(blocks.data(), residuals.data(), jacobians.data()));
    constexpr double kStep = 1e-6;
    for (std::size_t b = 0; b < sizes.size(); ++b) {
      const int size = sizes[b];
      const int tangent = size == 4 ? 3 : size;
      Eigen::MatrixXd analytic = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          jacobians[b], residual_count, size);
      if (size == 4) {
        Eigen::Matrix<double, 4, 3, Eigen::RowMajor> plus_jacobian;
        manifold_.PlusJacobian(blocks[b], plus_jacobian.data());
        analytic = analytic * plus_jacobian;
      }
      const std::vector<double> original(blocks[b], blocks[b] + size);
      for (int k = 0; k < tangent; ++k) {
        for (const double sign : {1.0, -1.0}) {
          Eigen::VectorXd delta = Eigen::VectorXd::Zero(tangent);
          delta[k] = sign * kStep;
          if (size == 4) {
            manifold_.Plus(original.data(), delta.data(), blocks[b]);
          } else {
            for (int i = 0; i < size; ++i) blocks[b][i] = original[i] + delta[i];
          }
          ASSERT_TRUE(cost.Evaluate(blocks.data(), (sign > 0 ? high : low).data(), nullptr));
        }
        std::copy(original.begin(), original.end(), blocks[b]);
        for (int r = 0; r < residual_count; ++r) {
          const double numeric = (high[r] - low[r]) / (2.0 * kStep);
          EXPECT_NEAR(analytic(r, k), numeric, 1e-6 * std::max(1.0, std::abs(numeric)))
              << what << ": block " << b << ", residual " << r << ", tangent " << k;
        }
      }
    }
  }

  core::BodyTemplate body_;
  SkeletonModel model_;
  PoseSolverInput input_;
  JointQuaternionManifold manifold_;
  std::mt19937 random_{7};
};

TEST_F(CostGradientTest, MarkerCostJacobiansMatchNumericOnes) {
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<double> parameters = RandomParameters();
    for (int m = 0; m < model_.MarkerCount(); ++m) {
      const MarkerCost cost(model_, m, input_);
      ExpectGradientsMatch(cost, cost.ParameterBlocks(parameters.data()), model_.marker(m).name.c_str());
    }
  }
}

TEST_F(CostGradientTest, MarkerCostWithFreeGeometryMatchesNumericJacobians) {
  SubjectGeometry geometry;
  for (const core::Joint& joint : body_.skeleton.joints()) geometry.joint_offsets.push_back(joint.offset_in_parent);
  for (const core::MarkerAttachment& marker : body_.marker_set.markers) {
    geometry.marker_offsets.push_back(marker.offset_in_joint);
  }
  for (int trial = 0; trial < 3; ++trial) {
    std::vector<double> parameters = RandomParameters();
    for (int m = 0; m < model_.MarkerCount(); ++m) {
      const MarkerCost cost(model_, m, input_, MarkerGeometry::kFree);
      ExpectGradientsMatch(cost, cost.ParameterBlocks(parameters.data(), &geometry), model_.marker(m).name.c_str());
    }
  }
}

TEST_F(CostGradientTest, PriorAndLimitJacobiansMatchNumericOnes) {
  const PriorWeights weights{0.01, 0.02, 0.003, 0.5};
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<double> parameters = RandomParameters();
    input_.previous_parameters = RandomParameters();
    for (const ModelJoint& joint : model_.joints()) {
      double* block = parameters.data() + joint.first_parameter;
      if (joint.joint.type == core::JointType::kFreeRoot) {
        std::unique_ptr<ceres::CostFunction> translation(MakeTranslationPrior(joint, input_, weights));
        ExpectGradientsMatch(*translation, {block}, "root translation");
        block += 3;
      }
      std::unique_ptr<ceres::CostFunction> prior(MakeRotationPrior(joint, input_, weights));
      if (prior) ExpectGradientsMatch(*prior, {block}, (joint.joint.name + " prior").c_str());
      std::unique_ptr<ceres::CostFunction> limit(MakeLimitCost(joint, weights));
      if (limit) ExpectGradientsMatch(*limit, {block}, (joint.joint.name + " limits").c_str());
    }
  }
}

TEST_F(CostGradientTest, ManifoldPlusAndMinusAreInverse) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    Eigen::Vector4d x(uniform(random_), uniform(random_), uniform(random_), uniform(random_));
    x.normalize();
    const Eigen::Vector3d delta(uniform(random_), uniform(random_), uniform(random_));
    Eigen::Vector4d y;
    ASSERT_TRUE(manifold_.Plus(x.data(), delta.data(), y.data()));
    Eigen::Vector3d back;
    ASSERT_TRUE(manifold_.Minus(y.data(), x.data(), back.data()));
    EXPECT_LT((back - delta).norm(), 1e-12);
    // R(x ⊞ δ) = R(x) · Exp(δ): the step is in the joint's own frame.
    const Eigen::Quaterniond expected = QuaternionFromWxyz(x.data()) *
                                        Eigen::Quaterniond(Eigen::AngleAxisd(delta.norm(), delta.normalized()));
    EXPECT_LT(expected.angularDistance(QuaternionFromWxyz(y.data())), 1e-12);
  }
}

TEST(EulerAnglesTest, AgreeWithCoreForEveryOrder) {
  std::mt19937 random(3);
  std::uniform_real_distribution<double> uniform(-1.4, 1.4);
  for (const core::EulerOrder order : {core::EulerOrder::kXYZ, core::EulerOrder::kXZY, core::EulerOrder::kYXZ,
                                       core::EulerOrder::kYZX, core::EulerOrder::kZXY, core::EulerOrder::kZYX}) {
    for (int trial = 0; trial < 200; ++trial) {
      const Eigen::Vector3d angles(2.0 * uniform(random), uniform(random), 2.0 * uniform(random));
      const Eigen::Quaterniond q = core::QuaternionFromEuler(order, angles);
      const double wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
      double ours[3];
      EulerAnglesOfQuaternion(order, wxyz, ours);
      const Eigen::Vector3d expected = core::EulerFromQuaternion(order, q);
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(ours[i], expected[i], 1e-9) << core::ToString(order) << " angle " << i;
    }
  }
}

}  // namespace
}  // namespace opticap::solve
