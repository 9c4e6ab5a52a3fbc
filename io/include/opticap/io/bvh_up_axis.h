#pragma once
// The up axis of a BVH file and the rotation between it and opticap's world.
//
// opticap's world is Z up. Most BVH files (and the tools that read them) are
// Y up; opticap writes Y up by default and converts with one rotation of the
// whole skeleton and motion, -90° about X:
//   x_bvh = x,  y_bvh = z,  z_bvh = -y
// (forward −Y of the world becomes +Z of the file; right-handed both sides).
// kZ keeps the axes as they are (no rotation).

#include <optional>
#include <string_view>

#include <Eigen/Core>

namespace opticap::io {

enum class BvhUpAxis { kY, kZ };

std::string_view ToString(BvhUpAxis axis);  // "y", "z"
std::optional<BvhUpAxis> ParseBvhUpAxis(std::string_view text);  // "y", "z", case-insensitive

// p_in_file = FileFromWorld(axis) · p_in_world. A proper rotation (det +1).
Eigen::Matrix3d FileFromWorld(BvhUpAxis axis);

}  // namespace opticap::io
