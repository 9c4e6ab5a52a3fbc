#pragma once
// A capsule in the world: the points within radius_m of the segment a–b.
// The synthetic body is a set of them, one or more per bone; they hide
// markers from cameras whose rays pass through them.

#include <Eigen/Core>

namespace opticap::synthetic {

struct Capsule {
  Eigen::Vector3d a_in_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_in_world = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
};

}  // namespace opticap::synthetic
