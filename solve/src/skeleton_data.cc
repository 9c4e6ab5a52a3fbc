#include "opticap/solve/skeleton_data.h"

#include <string>

#include "opticap/core/error.h"

namespace opticap::solve {

SkeletonData::SkeletonData(const SkeletonModel& model)
    : world_from_joint(model.JointCount(), Eigen::Quaterniond::Identity()),
      joint_in_world(model.JointCount(), Eigen::Vector3d::Zero()),
      marker_in_world(model.MarkerCount(), Eigen::Vector3d::Zero()) {}

void ForwardKinematics(const SkeletonModel& model, std::span<const double> parameters, SkeletonData& data) {
  if (static_cast<int>(parameters.size()) != model.ParameterCount()) {
    throw core::Error("forward kinematics: " + std::to_string(parameters.size()) + " parameters for a model of " +
                      std::to_string(model.ParameterCount()));
  }
  if (static_cast<int>(data.world_from_joint.size()) != model.JointCount() ||
      static_cast<int>(data.joint_in_world.size()) != model.JointCount() ||
      static_cast<int>(data.marker_in_world.size()) != model.MarkerCount()) {
    throw core::Error("forward kinematics: the skeleton data was not made for this model");
  }
  for (int i = 0; i < model.JointCount(); ++i) {
    const ModelJoint& joint = model.joint(i);
    const double* block = parameters.data() + joint.first_parameter;
    const Eigen::Quaterniond local_rotation = JointRotation(joint.joint, block);
    const int parent = joint.joint.parent;
    if (parent < 0) {
      data.world_from_joint[i] = local_rotation;
      data.joint_in_world[i] = Eigen::Vector3d(block[0], block[1], block[2]);
    } else {
      data.world_from_joint[i] = data.world_from_joint[parent] * local_rotation;
      data.joint_in_world[i] = data.joint_in_world[parent] + data.world_from_joint[parent] * joint.joint.offset_in_parent;
    }
  }
  for (int m = 0; m < model.MarkerCount(); ++m) {
    const core::MarkerAttachment& marker = model.marker(m);
    data.marker_in_world[m] = data.joint_in_world[marker.joint] + data.world_from_joint[marker.joint] * marker.offset_in_joint;
  }
}

}  // namespace opticap::solve
