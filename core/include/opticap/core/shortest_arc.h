#pragma once
// The rotation turning one direction onto another by the shortest arc.
// Eigen::Quaternion::FromTwoVectors, compiled once here: inline, its 2×3 SVD
// (for opposite directions) costs every source calling it several seconds
// of compile time.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace opticap::core {

// The unit quaternion q with q · from ∥ to, turning about from × to by the
// angle between them. Neither vector need be unit; for opposite directions
// the axis is some direction perpendicular to both.
Eigen::Quaterniond ShortestArcRotation(const Eigen::Vector3d& from, const Eigen::Vector3d& to);

}  // namespace opticap::core
