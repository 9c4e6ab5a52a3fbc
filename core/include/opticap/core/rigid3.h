#pragma once
// A rigid transform b_from_a: p_in_b = rotation * p_in_a + translation.
// Named by the frames it maps between, composing left to right:
// cam_from_world = cam_from_rig * rig_from_world.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace opticap::core {

struct Rigid3 {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  static Rigid3 Identity() { return {}; }

  Eigen::Vector3d operator*(const Eigen::Vector3d& p_in_a) const {
    return rotation * p_in_a + translation;
  }

  // (c_from_b * b_from_a) = c_from_a
  Rigid3 operator*(const Rigid3& b_from_a) const {
    return {rotation * b_from_a.rotation, rotation * b_from_a.translation + translation};
  }

  Rigid3 Inverse() const {
    const Eigen::Quaterniond inverse_rotation = rotation.conjugate();
    return {inverse_rotation, -(inverse_rotation * translation)};
  }

  Eigen::Matrix3d RotationMatrix() const { return rotation.toRotationMatrix(); }
};

}  // namespace opticap::core
