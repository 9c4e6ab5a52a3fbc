#pragma once
// The skeleton solver's model: a skeleton with one free root and a marker set
// on it, laid out for optimisation. Immutable once built; every algorithm
// takes it by const reference and keeps its own scratch (SkeletonData,
// skeleton_data.h), so threads share one model.
//
// Parameters. A pose of the model is one flat vector of doubles, joint by
// joint in skeleton order, each joint's block holding what its type frees:
//   kFreeRoot   7: translation x, y, z (metres, world), then the rotation as
//               a unit quaternion w, x, y, z (R = the local rotation)
//   kBall       4: the local rotation as a unit quaternion w, x, y, z
//   kUniversal  2: angle about axis_a, then about axis_b (radians):
//               R = Rot(axis_a, θ1) · Rot(axis_b, θ2)
//   kHinge      1: angle about axis_a (radians)
//   kFixed      0: R = identity
// All zeros but the quaternions' w is the reference pose (the T-pose, where
// every local rotation is the identity), standing where the skeleton's root
// offset puts it. Tangent counts (what an optimiser moves) are 6, 3, 2, 1, 0.

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "opticap/core/body_template.h"
#include "opticap/core/marker_set.h"
#include "opticap/core/motion.h"
#include "opticap/core/skeleton.h"

namespace opticap::solve {

struct ModelJoint {
  core::Joint joint;        // name, parent, offset, type, axes, limits
  int first_parameter = 0;  // index of its block in the parameter vector
  int parameter_count = 0;  // 7, 4, 2, 1 or 0 (see above)
  int tangent_count = 0;    // 6, 3, 2, 1 or 0
  // Joints from the root down to this one (both included) that move: those
  // whose parameters move a point fixed to this joint.
  std::vector<int> moving_chain;
};

struct ModelMarker {
  core::MarkerAttachment attachment;  // name, joint, offset_in_joint (metres), weight
};

class SkeletonModel {
 public:
  // Throws core::Error naming the joint or marker at fault when the skeleton
  // has no joint, more than one root, a root that is not kFreeRoot or a
  // kFreeRoot joint below the root; when a hinge or universal axis is not a
  // unit vector; when the marker set fails core::MarkerSet::Check, or a
  // marker's offset or weight is not finite (or the weight negative).
  SkeletonModel(core::Skeleton skeleton, core::MarkerSet marker_set);
  explicit SkeletonModel(const core::BodyTemplate& body);

  const core::Skeleton& skeleton() const { return skeleton_; }
  const core::MarkerSet& marker_set() const { return marker_set_; }
  const std::vector<ModelJoint>& joints() const { return joints_; }
  const ModelJoint& joint(int index) const { return joints_[index]; }
  int JointCount() const { return static_cast<int>(joints_.size()); }
  const core::MarkerAttachment& marker(int index) const { return marker_set_.markers[index]; }
  int MarkerCount() const { return static_cast<int>(marker_set_.markers.size()); }

  int ParameterCount() const { return parameter_count_; }
  int TangentCount() const { return tangent_count_; }

  // The reference pose's parameters (see the file comment).
  std::vector<double> ReferenceParameters() const;

  // The core::Pose of a parameter vector: local rotations by joint type,
  // translations the skeleton's offsets (the root's its parameters). Throws
  // core::Error when the vector's size is not ParameterCount().
  core::Pose PoseFromParameters(std::span<const double> parameters) const;

  // The parameters nearest a core::Pose: each local rotation projected onto
  // what its joint frees (a hinge keeps the twist about its axis, a
  // universal joint the two angles that best match, a fixed joint nothing);
  // translations other than the root's are ignored. Throws core::Error when
  // the pose's sizes do not match the skeleton.
  std::vector<double> ParametersFromPose(const core::Pose& pose) const;

 private:
  core::Skeleton skeleton_;
  core::MarkerSet marker_set_;
  std::vector<ModelJoint> joints_;
  int parameter_count_ = 0;
  int tangent_count_ = 0;
};

// A joint's local rotation from its parameter block (see the file comment).
Eigen::Quaterniond JointRotation(const core::Joint& joint, const double* parameters);

// The block of a joint nearest the local rotation R (translation untouched
// for a root): the quaternion itself for a ball or a root, the twist about
// axis_a for a hinge, the two angles of Rot(a, θ1) · Rot(b, θ2) that carry
// axis_b where R does and then best match R for a universal joint.
void SetJointRotation(const core::Joint& joint, const Eigen::Quaterniond& local_rotation, double* parameters);

// The pose a fraction t of the way from parameters a to b, joint by joint:
// rotations by slerp, angles and the root's position linearly. t = 2
// extrapolates a frame beyond b at constant velocity.
std::vector<double> InterpolatedParameters(const SkeletonModel& model, const std::vector<double>& a,
                                           const std::vector<double>& b, double t);

}  // namespace opticap::solve
