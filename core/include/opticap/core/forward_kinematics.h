#pragma once
// Forward kinematics over a skeleton, parents first:
//   Q_i = Q_parent(i) · R_i
//   x_i = x_parent(i) + Q_parent(i) · t_i
// with R_i, t_i the pose's local rotation and translation; for a root Q_parent
// is the identity and x_parent the origin. The inverse gives the local
// rotations back from world ones: R_i = Q_parent(i)ᵀ · Q_i.

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "opticap/core/motion.h"
#include "opticap/core/skeleton.h"

namespace opticap::core {

// World orientation and position of every joint for one pose.
struct WorldPose {
  std::vector<Eigen::Quaterniond> world_from_joint;  // Q_i
  std::vector<Eigen::Vector3d> joint_in_world;       // x_i
};

// Throws Error when the pose does not have one rotation and translation per joint.
void ForwardKinematics(const Skeleton& skeleton, const Pose& pose, WorldPose& world);
WorldPose ForwardKinematics(const Skeleton& skeleton, const Pose& pose);

// Local rotations from world ones (R_i = Q_parentᵀ Q_i); translations are
// recovered likewise (t_i = Q_parentᵀ (x_i - x_parent)).
Pose LocalPoseFromWorld(const Skeleton& skeleton, const WorldPose& world);

}  // namespace opticap::core
