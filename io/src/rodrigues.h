#pragma once
// Rotations as Rodrigues vectors (axis × angle in radians), the form OpenCV's
// cv::Rodrigues and the rig files of anipose and Pose2Sim use, and their
// conversion to and from unit quaternions.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace opticap::io {

// The rotation by |rodrigues| radians about rodrigues / |rodrigues|; the
// identity for the zero vector. Exact to rounding for every angle (a Taylor
// series near zero).
Eigen::Quaterniond QuaternionFromRodrigues(const Eigen::Vector3d& rodrigues);

// The Rodrigues vector of a unit quaternion, with the angle in [0, π].
Eigen::Vector3d RodriguesFromQuaternion(const Eigen::Quaterniond& rotation);

}  // namespace opticap::io
