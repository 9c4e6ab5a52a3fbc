#pragma once
// Euler angle orders and their composition, as BVH channels use them: the
// channel list "Zrotation Xrotation Yrotation" (order ZXY) means
// R = Rz(z) · Rx(x) · Ry(y), rotations about the axes of the joint's frame
// applied left to right (intrinsic).

#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace opticap::core {

enum class EulerOrder { kXYZ, kXZY, kYXZ, kYZX, kZXY, kZYX };

std::string_view ToString(EulerOrder order);  // "XYZ", ...
std::optional<EulerOrder> ParseEulerOrder(std::string_view text);  // case-insensitive

// The axis (0 = x, 1 = y, 2 = z) that comes at position i of the order.
int EulerAxis(EulerOrder order, int i);

// angles_rad[i] is the angle about EulerAxis(order, i).
Eigen::Quaterniond QuaternionFromEuler(EulerOrder order, const Eigen::Vector3d& angles_rad);
// The inverse: angles with the middle one in [-π/2, π/2] and the others in
// (-π, π]. At gimbal lock the first angle takes all the shared rotation.
Eigen::Vector3d EulerFromQuaternion(EulerOrder order, const Eigen::Quaterniond& rotation);

}  // namespace opticap::core
