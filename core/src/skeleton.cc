#include "opticap/core/skeleton.h"

#include <set>

#include "opticap/core/error.h"

namespace opticap::core {

std::string_view ToString(JointType type) {
  switch (type) {
    case JointType::kFreeRoot: return "free";
    case JointType::kBall: return "ball";
    case JointType::kUniversal: return "universal";
    case JointType::kHinge: return "hinge";
    case JointType::kFixed: return "fixed";
  }
  return "unknown";
}

Skeleton::Skeleton(std::vector<Joint> joints) : joints_(std::move(joints)) {
  std::set<std::string, std::less<>> names;
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    const Joint& joint = joints_[i];
    if (joint.name.empty()) throw Error("skeleton: joint " + std::to_string(i) + " has no name");
    if (!names.insert(joint.name).second) throw Error("skeleton: joint name '" + joint.name + "' used twice");
    if (joint.parent >= static_cast<int>(i) || joint.parent < -1) {
      throw Error("skeleton: joint '" + joint.name + "' must come after its parent (parents first, no cycles)");
    }
    if (!joint.offset_in_parent.allFinite()) throw Error("skeleton: joint '" + joint.name + "' has a non-finite offset");
  }
}

int Skeleton::FindJoint(std::string_view name) const {
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    if (joints_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

std::vector<int> Skeleton::Children(int index) const {
  std::vector<int> children;
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    if (joints_[i].parent == index) children.push_back(static_cast<int>(i));
  }
  return children;
}

std::vector<int> Skeleton::Roots() const { return Children(-1); }

}  // namespace opticap::core
