#include "opticap/solve/skeleton_model.h"

#include <cmath>
#include <numbers>
#include <string>

#include "opticap/core/error.h"

namespace opticap::solve {
namespace {

int ParameterCountOf(core::JointType type) {
  switch (type) {
    case core::JointType::kFreeRoot:
      return 7;
    case core::JointType::kBall:
      return 4;
    case core::JointType::kUniversal:
      return 2;
    case core::JointType::kHinge:
      return 1;
    case core::JointType::kFixed:
      return 0;
  }
  return 0;
}

// What an optimiser moves: a quaternion's 4 values have 3 degrees of freedom.
int TangentCountOf(core::JointType type) {
  switch (type) {
    case core::JointType::kFreeRoot:
      return 6;
    case core::JointType::kBall:
      return 3;
    default:
      return ParameterCountOf(type);
  }
}

bool IsUnit(const Eigen::Vector3d& axis) { return axis.allFinite() && std::abs(axis.norm() - 1.0) < 1e-9; }

void CheckJoints(const core::Skeleton& skeleton) {
  if (skeleton.JointCount() == 0) throw core::Error("skeleton model: the skeleton has no joint");
  const std::vector<int> roots = skeleton.Roots();
  if (roots.size() != 1) {
    throw core::Error("skeleton model: the skeleton has " + std::to_string(roots.size()) + " roots, not one");
  }
  for (const core::Joint& joint : skeleton.joints()) {
    const bool is_root = joint.parent < 0;
    if (is_root && joint.type != core::JointType::kFreeRoot) {
      throw core::Error("skeleton model: root joint '" + joint.name + "' is " + std::string(core::ToString(joint.type)) +
                        ", not a free root");
    }
    if (!is_root && joint.type == core::JointType::kFreeRoot) {
      throw core::Error("skeleton model: joint '" + joint.name + "' below the root is a free root");
    }
    const bool uses_a = joint.type == core::JointType::kHinge || joint.type == core::JointType::kUniversal;
    if ((uses_a && !IsUnit(joint.axis_a)) || (joint.type == core::JointType::kUniversal && !IsUnit(joint.axis_b))) {
      throw core::Error("skeleton model: joint '" + joint.name + "' has an axis that is not a unit vector");
    }
  }
}

void CheckMarkers(const core::MarkerSet& marker_set, int joint_count) {
  marker_set.Check(joint_count);
  for (const core::MarkerAttachment& marker : marker_set.markers) {
    if (!marker.offset_in_joint.allFinite()) {
      throw core::Error("skeleton model: marker '" + marker.name + "' has an offset that is not finite");
    }
    if (!std::isfinite(marker.weight) || marker.weight < 0.0) {
      throw core::Error("skeleton model: marker '" + marker.name + "' has a weight that is negative or not finite");
    }
  }
}

// The angle about `axis` that carries `from` nearest `to` (both projected
// onto the plane normal to the axis).
double AngleAbout(const Eigen::Vector3d& axis, const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  const Eigen::Vector3d from_in_plane = from - from.dot(axis) * axis;
  const Eigen::Vector3d to_in_plane = to - to.dot(axis) * axis;
  return std::atan2(axis.dot(from_in_plane.cross(to_in_plane)), from_in_plane.dot(to_in_plane));
}

// A unit vector normal to `axis`.
Eigen::Vector3d NormalTo(const Eigen::Vector3d& axis) {
  const Eigen::Vector3d other = std::abs(axis.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return axis.cross(other).normalized();
}

}  // namespace

SkeletonModel::SkeletonModel(core::Skeleton skeleton, core::MarkerSet marker_set)
    : skeleton_(std::move(skeleton)), marker_set_(std::move(marker_set)) {
  CheckJoints(skeleton_);
  CheckMarkers(marker_set_, skeleton_.JointCount());
  joints_.reserve(skeleton_.JointCount());
  for (const core::Joint& joint : skeleton_.joints()) {
    ModelJoint model_joint;
    model_joint.joint = joint;
    model_joint.first_parameter = parameter_count_;
    model_joint.parameter_count = ParameterCountOf(joint.type);
    model_joint.tangent_count = TangentCountOf(joint.type);
    if (joint.parent >= 0) model_joint.moving_chain = joints_[joint.parent].moving_chain;
    if (model_joint.parameter_count > 0) model_joint.moving_chain.push_back(static_cast<int>(joints_.size()));
    parameter_count_ += model_joint.parameter_count;
    tangent_count_ += model_joint.tangent_count;
    joints_.push_back(std::move(model_joint));
  }
}

SkeletonModel::SkeletonModel(const core::BodyTemplate& body) : SkeletonModel(body.skeleton, body.marker_set) {}

std::vector<double> SkeletonModel::ReferenceParameters() const {
  std::vector<double> parameters(parameter_count_, 0.0);
  for (const ModelJoint& joint : joints_) {
    double* block = parameters.data() + joint.first_parameter;
    if (joint.joint.type == core::JointType::kFreeRoot) {
      Eigen::Map<Eigen::Vector3d>{block} = joint.joint.offset_in_parent;
      block[3] = 1.0;
    } else if (joint.joint.type == core::JointType::kBall) {
      block[0] = 1.0;
    }
  }
  return parameters;
}

core::Pose SkeletonModel::PoseFromParameters(std::span<const double> parameters) const {
  if (static_cast<int>(parameters.size()) != parameter_count_) {
    throw core::Error("skeleton model: " + std::to_string(parameters.size()) + " parameters for a model of " +
                      std::to_string(parameter_count_));
  }
  core::Pose pose;
  pose.local_rotations.reserve(joints_.size());
  pose.local_translations.reserve(joints_.size());
  for (const ModelJoint& joint : joints_) {
    const double* block = parameters.data() + joint.first_parameter;
    pose.local_rotations.push_back(JointRotation(joint.joint, block));
    pose.local_translations.push_back(joint.joint.type == core::JointType::kFreeRoot
                                          ? Eigen::Vector3d(block[0], block[1], block[2])
                                          : joint.joint.offset_in_parent);
  }
  return pose;
}

std::vector<double> SkeletonModel::ParametersFromPose(const core::Pose& pose) const {
  if (pose.local_rotations.size() != joints_.size() || pose.local_translations.size() != joints_.size()) {
    throw core::Error("skeleton model: a pose of " + std::to_string(pose.local_rotations.size()) +
                      " rotations for a model of " + std::to_string(joints_.size()) + " joints");
  }
  std::vector<double> parameters = ReferenceParameters();
  for (int i = 0; i < JointCount(); ++i) {
    double* block = parameters.data() + joints_[i].first_parameter;
    SetJointRotation(joints_[i].joint, pose.local_rotations[i], block);
    if (joints_[i].joint.type == core::JointType::kFreeRoot) Eigen::Map<Eigen::Vector3d>{block} = pose.local_translations[i];
  }
  return parameters;
}

Eigen::Quaterniond JointRotation(const core::Joint& joint, const double* parameters) {
  switch (joint.type) {
    case core::JointType::kFreeRoot:
      return Eigen::Quaterniond(parameters[3], parameters[4], parameters[5], parameters[6]).normalized();
    case core::JointType::kBall:
      return Eigen::Quaterniond(parameters[0], parameters[1], parameters[2], parameters[3]).normalized();
    case core::JointType::kUniversal:
      return Eigen::Quaterniond(Eigen::AngleAxisd(parameters[0], joint.axis_a)) *
             Eigen::Quaterniond(Eigen::AngleAxisd(parameters[1], joint.axis_b));
    case core::JointType::kHinge:
      return Eigen::Quaterniond(Eigen::AngleAxisd(parameters[0], joint.axis_a));
    case core::JointType::kFixed:
      break;
  }
  return Eigen::Quaterniond::Identity();
}

void SetJointRotation(const core::Joint& joint, const Eigen::Quaterniond& local_rotation, double* parameters) {
  const Eigen::Quaterniond rotation = local_rotation.normalized();
  switch (joint.type) {
    case core::JointType::kFreeRoot:
    case core::JointType::kBall: {
      double* quaternion = joint.type == core::JointType::kFreeRoot ? parameters + 3 : parameters;
      quaternion[0] = rotation.w();
      quaternion[1] = rotation.x();
      quaternion[2] = rotation.y();
      quaternion[3] = rotation.z();
      return;
    }
    case core::JointType::kHinge:
      parameters[0] = 2.0 * std::atan2(rotation.vec().dot(joint.axis_a), rotation.w());
      if (parameters[0] > std::numbers::pi) parameters[0] -= 2.0 * std::numbers::pi;
      if (parameters[0] <= -std::numbers::pi) parameters[0] += 2.0 * std::numbers::pi;
      return;
    case core::JointType::kUniversal: {
      // Rot(b, θ2) leaves b where it is, so R·b = Rot(a, θ1)·b gives θ1; θ2
      // then turns a normal of b as Rot(a, θ1)ᵀ·R does.
      const Eigen::Vector3d& a = joint.axis_a;
      const Eigen::Vector3d& b = joint.axis_b;
      parameters[0] = AngleAbout(a, b, rotation * b);
      const Eigen::Quaterniond rest = Eigen::Quaterniond(Eigen::AngleAxisd(-parameters[0], a)) * rotation;
      const Eigen::Vector3d normal = NormalTo(b);
      parameters[1] = AngleAbout(b, normal, rest * normal);
      return;
    }
    case core::JointType::kFixed:
      return;
  }
}

std::vector<double> InterpolatedParameters(const SkeletonModel& model, const std::vector<double>& a,
                                           const std::vector<double>& b, double t) {
  std::vector<double> out = a;
  for (const ModelJoint& joint : model.joints()) {
    const int first = joint.first_parameter;
    int angles_begin = first, angles_end = first + joint.parameter_count;
    if (joint.joint.type == core::JointType::kFreeRoot || joint.joint.type == core::JointType::kBall) {
      const int q = joint.joint.type == core::JointType::kFreeRoot ? first + 3 : first;
      const Eigen::Quaterniond qa(a[q], a[q + 1], a[q + 2], a[q + 3]);
      const Eigen::Quaterniond qb(b[q], b[q + 1], b[q + 2], b[q + 3]);
      const Eigen::Quaterniond between = qa.slerp(t, qb).normalized();
      out[q] = between.w();
      out[q + 1] = between.x();
      out[q + 2] = between.y();
      out[q + 3] = between.z();
      angles_end = joint.joint.type == core::JointType::kFreeRoot ? first + 3 : first;
    }
    for (int i = angles_begin; i < angles_end; ++i) out[i] = a[i] + t * (b[i] - a[i]);
  }
  return out;
}

}  // namespace opticap::solve
