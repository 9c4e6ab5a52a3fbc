#pragma once
// The capture volume: the box, standing on the floor (z = 0) and centred on
// the world origin in x and y, where subjects move and every camera looks.

#include <Eigen/Core>

namespace opticap::synthetic {

struct CaptureVolume {
  Eigen::Vector3d size_m{4.0, 4.0, 2.5};  // x, y, z extents

  Eigen::Vector3d Centre() const { return {0.0, 0.0, 0.5 * size_m.z()}; }
  Eigen::Vector3d Min() const { return {-0.5 * size_m.x(), -0.5 * size_m.y(), 0.0}; }
  Eigen::Vector3d Max() const { return {0.5 * size_m.x(), 0.5 * size_m.y(), size_m.z()}; }
  bool Contains(const Eigen::Vector3d& p_in_world) const {
    return (p_in_world.array() >= Min().array()).all() && (p_in_world.array() <= Max().array()).all();
  }
};

}  // namespace opticap::synthetic
