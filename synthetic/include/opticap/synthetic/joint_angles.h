#pragma once
// The angles of a joint's local rotation in the convention its limits use
// (core::JointLimits), and the rotation back from them:
//   ball and free joints  Euler angles in limits.order (core/euler.h), the
//                         middle angle in [-π/2, π/2];
//   hinge                 component 0: the angle about axis_a (right-handed,
//                         in (-π, π]); components 1 and 2 are 0;
//   universal             components 0 and 1: R = R(axis_a, α) · R(axis_b, β),
//                         the rotation about axis_a first; component 2 is 0;
//   fixed                 all 0.
// For a rotation a hinge or universal joint cannot make, the angles are
// those of the nearest rotation it can make in the sense of a swing-twist
// (hinge) or Euler (universal) decomposition; JointTypeResidual says how far
// off the rotation was.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "opticap/core/skeleton.h"

namespace opticap::synthetic {

// Throws core::Error when a universal joint's axes are parallel or zero, or a
// hinge's axis is zero.
Eigen::Vector3d JointAnglesFromRotation(const core::Joint& joint, const Eigen::Quaterniond& local_rotation);
Eigen::Quaterniond RotationFromJointAngles(const core::Joint& joint, const Eigen::Vector3d& angles_rad);

// Angle (radians) between the rotation and the nearest one the joint type
// allows: 0 for ball and free joints; for a fixed joint the rotation's angle.
double JointTypeResidual(const core::Joint& joint, const Eigen::Quaterniond& local_rotation);

// Whether the angles lie within the joint's limits, each widened by
// tolerance_rad. True for joints whose limits are disabled. Only the
// components the joint type uses are compared (see above).
bool WithinJointLimits(const core::Joint& joint, const Eigen::Vector3d& angles_rad, double tolerance_rad = 1e-9);

// The number of angle components a joint type uses: 3 (free, ball), 2
// (universal), 1 (hinge), 0 (fixed).
int JointAngleCount(core::JointType type);

}  // namespace opticap::synthetic
