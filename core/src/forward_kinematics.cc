#include "opticap/core/forward_kinematics.h"

#include "opticap/core/error.h"

namespace opticap::core {
namespace {

void CheckSizes(const Skeleton& skeleton, std::size_t rotations, std::size_t translations, const char* what) {
  const auto joints = static_cast<std::size_t>(skeleton.JointCount());
  if (rotations != joints || translations != joints) {
    throw Error(std::string(what) + ": pose has " + std::to_string(rotations) + " rotations and " +
                std::to_string(translations) + " translations for " + std::to_string(joints) + " joints");
  }
}

}  // namespace

void ForwardKinematics(const Skeleton& skeleton, const Pose& pose, WorldPose& world) {
  CheckSizes(skeleton, pose.local_rotations.size(), pose.local_translations.size(), "forward kinematics");
  const int count = skeleton.JointCount();
  world.world_from_joint.resize(count);
  world.joint_in_world.resize(count);
  for (int i = 0; i < count; ++i) {
    const int parent = skeleton.joint(i).parent;
    if (parent < 0) {
      world.world_from_joint[i] = pose.local_rotations[i];
      world.joint_in_world[i] = pose.local_translations[i];
    } else {
      const Eigen::Quaterniond& world_from_parent = world.world_from_joint[parent];
      world.world_from_joint[i] = world_from_parent * pose.local_rotations[i];
      world.joint_in_world[i] = world.joint_in_world[parent] + world_from_parent * pose.local_translations[i];
    }
  }
}

WorldPose ForwardKinematics(const Skeleton& skeleton, const Pose& pose) {
  WorldPose world;
  ForwardKinematics(skeleton, pose, world);
  return world;
}

Pose LocalPoseFromWorld(const Skeleton& skeleton, const WorldPose& world) {
  CheckSizes(skeleton, world.world_from_joint.size(), world.joint_in_world.size(), "inverse kinematics");
  const int count = skeleton.JointCount();
  Pose pose;
  pose.local_rotations.resize(count);
  pose.local_translations.resize(count);
  for (int i = 0; i < count; ++i) {
    const int parent = skeleton.joint(i).parent;
    if (parent < 0) {
      pose.local_rotations[i] = world.world_from_joint[i];
      pose.local_translations[i] = world.joint_in_world[i];
    } else {
      const Eigen::Quaterniond parent_from_world = world.world_from_joint[parent].conjugate();
      pose.local_rotations[i] = parent_from_world * world.world_from_joint[i];
      pose.local_translations[i] = parent_from_world * (world.joint_in_world[i] - world.joint_in_world[parent]);
    }
  }
  return pose;
}

}  // namespace opticap::core
