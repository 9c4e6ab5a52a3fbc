#include "marker_cost.h"

#include <algorithm>

#include <Eigen/Geometry>

#include "quaternion_tangent.h"

namespace opticap::solve {
namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d skew;
  skew << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return skew;
}

using RowMajor3x4 = Eigen::Matrix<double, 3, 4, Eigen::RowMajor>;
using RowMajor3x3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

}  // namespace

MarkerCost::MarkerCost(const SkeletonModel& model, int marker, const PoseSolverInput& input)
    : model_(model), marker_(marker), input_(input) {
  for (int joint = model.marker(marker).joint; joint >= 0; joint = model.joint(joint).joint.parent) path_.push_back(joint);
  std::reverse(path_.begin(), path_.end());
  set_num_residuals(3);
  std::vector<int32_t>& sizes = *mutable_parameter_block_sizes();
  for (int joint : path_) {
    const ModelJoint& model_joint = model.joint(joint);
    if (model_joint.joint.type == core::JointType::kFreeRoot) {
      sizes.push_back(3);
      sizes.push_back(4);
      block_of_joint_.push_back(1);
    } else if (model_joint.parameter_count > 0) {
      block_of_joint_.push_back(static_cast<int>(sizes.size()));
      sizes.push_back(model_joint.parameter_count);
    } else {
      block_of_joint_.push_back(-1);
    }
  }
}

std::vector<double*> MarkerCost::ParameterBlocks(double* parameters) const {
  std::vector<double*> blocks;
  for (int joint : path_) {
    const ModelJoint& model_joint = model_.joint(joint);
    double* block = parameters + model_joint.first_parameter;
    if (model_joint.joint.type == core::JointType::kFreeRoot) {
      blocks.push_back(block);
      blocks.push_back(block + 3);
    } else if (model_joint.parameter_count > 0) {
      blocks.push_back(block);
    }
  }
  return blocks;
}

bool MarkerCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  // Forward kinematics down the path, keeping each joint's frame and its
  // parent's for the Jacobians.
  constexpr int kMaxDepth = 64;
  const int depth = static_cast<int>(path_.size());
  if (depth > kMaxDepth) return false;
  Eigen::Quaterniond world_from_joint[kMaxDepth];
  Eigen::Quaterniond world_from_parent[kMaxDepth];
  Eigen::Vector3d joint_in_world[kMaxDepth];
  for (int k = 0; k < depth; ++k) {
    const core::Joint& joint = model_.joint(path_[k]).joint;
    if (k == 0) {
      world_from_parent[k] = Eigen::Quaterniond::Identity();
      joint_in_world[k] = Eigen::Map<const Eigen::Vector3d>(parameters[0]);
      world_from_joint[k] = QuaternionFromWxyz(parameters[1]);
    } else {
      world_from_parent[k] = world_from_joint[k - 1];
      joint_in_world[k] = joint_in_world[k - 1] + world_from_parent[k] * joint.offset_in_parent;
      const int block = block_of_joint_[k];
      world_from_joint[k] =
          block < 0 ? world_from_parent[k] : world_from_parent[k] * JointRotation(joint, parameters[block]);
    }
  }
  const core::MarkerAttachment& marker = model_.marker(marker_);
  const Eigen::Vector3d p_in_world = joint_in_world[depth - 1] + world_from_joint[depth - 1] * marker.offset_in_joint;
  const double weight = input_.marker_weight[marker_];
  Eigen::Map<Eigen::Vector3d>{residuals} = weight * (p_in_world - input_.marker_in_world[marker_]);
  if (jacobians == nullptr) return true;

  if (jacobians[0] != nullptr) Eigen::Map<RowMajor3x3>{jacobians[0]} = weight * Eigen::Matrix3d::Identity();
  for (int k = 0; k < depth; ++k) {
    const int block = block_of_joint_[k];
    if (block < 0 || jacobians[block] == nullptr) continue;
    const core::Joint& joint = model_.joint(path_[k]).joint;
    const Eigen::Vector3d v = p_in_world - joint_in_world[k];
    switch (joint.type) {
      case core::JointType::kFreeRoot:
      case core::JointType::kBall: {
        const double* quaternion = k == 0 ? parameters[1] : parameters[block];
        const Eigen::Matrix3d dr_dtangent = -weight * Skew(v) * world_from_joint[k].toRotationMatrix();
        Eigen::Map<RowMajor3x4>{jacobians[block]} = dr_dtangent * AmbientFromTangent(quaternion);
        break;
      }
      case core::JointType::kHinge:
        Eigen::Map<Eigen::Vector3d>{jacobians[block]} = weight * (world_from_parent[k] * joint.axis_a).cross(v);
        break;
      case core::JointType::kUniversal: {
        Eigen::Map<Eigen::Matrix<double, 3, 2, Eigen::RowMajor>> jacobian(jacobians[block]);
        jacobian.col(0) = weight * (world_from_parent[k] * joint.axis_a).cross(v);
        jacobian.col(1) = weight * (world_from_joint[k] * joint.axis_b).cross(v);
        break;
      }
      case core::JointType::kFixed:
        break;
    }
  }
  return true;
}

}  // namespace opticap::solve
