#pragma once
// A skeleton: a tree of joints, parents before children, each with its offset
// from the parent in the reference pose (the T-pose, where every local
// rotation is the identity), a joint type and limits. Lengths in metres.

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "opticap/core/euler.h"

namespace opticap::core {

enum class JointType {
  kFreeRoot,   // 3 translations + 3 rotations
  kBall,       // 3 rotations
  kUniversal,  // 2 rotations, about axis_a then axis_b
  kHinge,      // 1 rotation about axis_a
  kFixed,      // no freedom; End Sites and rigid attachments
};

std::string_view ToString(JointType type);

// Limits of a joint's rotation, as Euler angles in `order` about the joint's
// own axes (for a hinge, only angle 0 is used; for a universal joint angles 0
// and 1). Disabled limits mean the joint is free.
struct JointLimits {
  bool enabled = false;
  EulerOrder order = EulerOrder::kZXY;
  Eigen::Vector3d min_rad = Eigen::Vector3d::Constant(-3.141592653589793);
  Eigen::Vector3d max_rad = Eigen::Vector3d::Constant(3.141592653589793);
};

struct Joint {
  std::string name;
  int parent = -1;  // index into Skeleton::joints(); -1 for a root
  Eigen::Vector3d offset_in_parent = Eigen::Vector3d::Zero();  // metres, in the parent's frame
  JointType type = JointType::kBall;
  Eigen::Vector3d axis_a = Eigen::Vector3d::UnitX();  // hinge and universal
  Eigen::Vector3d axis_b = Eigen::Vector3d::UnitY();  // universal
  JointLimits limits;
};

class Skeleton {
 public:
  Skeleton() = default;
  // Throws Error when a parent does not come before its child, a name is
  // empty or repeated, or an offset is not finite.
  explicit Skeleton(std::vector<Joint> joints);

  const std::vector<Joint>& joints() const { return joints_; }
  int JointCount() const { return static_cast<int>(joints_.size()); }
  const Joint& joint(int index) const { return joints_[index]; }
  int FindJoint(std::string_view name) const;  // -1 when absent
  std::vector<int> Children(int index) const;
  std::vector<int> Roots() const;

 private:
  std::vector<Joint> joints_;
};

}  // namespace opticap::core
