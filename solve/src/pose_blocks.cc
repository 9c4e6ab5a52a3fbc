#include "pose_blocks.h"

namespace opticap::solve {

void AddPoseBlocks(const SkeletonModel& model, double* parameters, const PoseSolverInput& input,
                   const PriorWeights& weights, bool root_priors, ceres::Manifold* manifold, ceres::Problem& problem) {
  for (const ModelJoint& joint : model.joints()) {
    double* block = parameters + joint.first_parameter;
    switch (joint.joint.type) {
      case core::JointType::kFreeRoot:
        problem.AddParameterBlock(block, 3);
        problem.AddParameterBlock(block + 3, 4, manifold);
        if (root_priors) {
          problem.AddResidualBlock(MakeTranslationPrior(joint, input, weights), nullptr, block);
          problem.AddResidualBlock(MakeRotationPrior(joint, input, weights), nullptr, block + 3);
        }
        continue;  // a free root has no limits
      case core::JointType::kBall:
        problem.AddParameterBlock(block, 4, manifold);
        break;
      case core::JointType::kUniversal:
      case core::JointType::kHinge:
        problem.AddParameterBlock(block, joint.parameter_count);
        break;
      case core::JointType::kFixed:
        continue;
    }
    problem.AddResidualBlock(MakeRotationPrior(joint, input, weights), nullptr, block);
    if (ceres::CostFunction* limit = MakeLimitCost(joint, weights)) problem.AddResidualBlock(limit, nullptr, block);
  }
}

}  // namespace opticap::solve
