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

MarkerCost::MarkerCost(const SkeletonModel& model, int marker, const PoseSolverInput& input,
                       MarkerGeometry geometry)
    : model_(model), marker_(marker), input_(input), geometry_(geometry) {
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
  pose_block_count_ = static_cast<int>(sizes.size());
  if (geometry_ == MarkerGeometry::kFree) {
    for (std::size_t k = 1; k < path_.size(); ++k) sizes.push_back(3);
    sizes.push_back(3);
  }
}

std::vector<double*> MarkerCost::ParameterBlocks(double* parameters, SubjectGeometry* geometry) const {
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
  if (geometry_ == MarkerGeometry::kFree) {
    for (std::size_t k = 1; k < path_.size(); ++k) blocks.push_back(geometry->joint_offsets[path_[k]].data());
    blocks.push_back(geometry->marker_offsets[marker_].data());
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
  const bool free_geometry = geometry_ == MarkerGeometry::kFree;
  // Block index of the offset of path joint k (k >= 1), and of the marker's.
  const auto offset_block = [this](int k) { return pose_block_count_ + k - 1; };
  const int marker_block = pose_block_count_ + depth - 1;
  for (int k = 0; k < depth; ++k) {
    const core::Joint& joint = model_.joint(path_[k]).joint;
    if (k == 0) {
      world_from_parent[k] = Eigen::Quaterniond::Identity();
      joint_in_world[k] = Eigen::Map<const Eigen::Vector3d>(parameters[0]);
      world_from_joint[k] = QuaternionFromWxyz(parameters[1]);
    } else {
      world_from_parent[k] = world_from_joint[k - 1];
      const Eigen::Vector3d offset = free_geometry ? Eigen::Vector3d(Eigen::Map<const Eigen::Vector3d>(parameters[offset_block(k)]))
                                                   : joint.offset_in_parent;
      joint_in_world[k] = joint_in_world[k - 1] + world_from_parent[k] * offset;
      const int block = block_of_joint_[k];
      world_from_joint[k] =
          block < 0 ? world_from_parent[k] : world_from_parent[k] * JointRotation(joint, parameters[block]);
    }
  }
  const Eigen::Vector3d marker_offset = free_geometry
                                            ? Eigen::Vector3d(Eigen::Map<const Eigen::Vector3d>(parameters[marker_block]))
                                            : model_.marker(marker_).offset_in_joint;
  const Eigen::Vector3d p_in_world = joint_in_world[depth - 1] + world_from_joint[depth - 1] * marker_offset;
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
  if (!free_geometry) return true;
  for (int k = 1; k < depth; ++k) {
    if (jacobians[offset_block(k)] != nullptr) {
      Eigen::Map<RowMajor3x3>{jacobians[offset_block(k)]} = weight * world_from_parent[k].toRotationMatrix();
    }
  }
  if (jacobians[marker_block] != nullptr) {
    Eigen::Map<RowMajor3x3>{jacobians[marker_block]} = weight * world_from_joint[depth - 1].toRotationMatrix();
  }
  return true;
}

}  // namespace opticap::solve
