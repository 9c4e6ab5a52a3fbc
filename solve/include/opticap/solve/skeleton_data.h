#pragma once
// Scratch for one thread's kinematics of a SkeletonModel (skeleton_model.h):
// sized once for the model, filled by ForwardKinematics. Threads share the
// model and keep one SkeletonData each.

#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "opticap/solve/skeleton_model.h"

namespace opticap::solve {

struct SkeletonData {
  explicit SkeletonData(const SkeletonModel& model);

  std::vector<Eigen::Quaterniond> world_from_joint;  // Q_i
  std::vector<Eigen::Vector3d> joint_in_world;       // x_i, metres
  std::vector<Eigen::Vector3d> marker_in_world;      // every model marker, metres
};

// Q_i = Q_parent(i) · R_i, x_i = x_parent(i) + Q_parent(i) · offset_i, and
// each marker at x_j + Q_j · offset_in_joint. Throws core::Error when the
// parameters or the data do not have the model's sizes.
void ForwardKinematics(const SkeletonModel& model, std::span<const double> parameters, SkeletonData& data);

}  // namespace opticap::solve
