#include "opticap/core/motion.h"

namespace opticap::core {

Pose Pose::Reference(const Skeleton& skeleton) {
  Pose pose;
  pose.local_rotations.assign(skeleton.JointCount(), Eigen::Quaterniond::Identity());
  pose.local_translations.reserve(skeleton.JointCount());
  for (const Joint& joint : skeleton.joints()) pose.local_translations.push_back(joint.offset_in_parent);
  return pose;
}

}  // namespace opticap::core
