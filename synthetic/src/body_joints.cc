#include "body_joints.h"

#include <string>
#include <vector>

#include "opticap/core/error.h"
#include "opticap/core/euler.h"
#include "opticap/synthetic/joint_angles.h"

namespace opticap::synthetic {

BodyJoints FindBodyJoints(const core::Skeleton& skeleton) {
  std::vector<std::string> missing;
  const auto find = [&](const std::string& name) {
    const int index = skeleton.FindJoint(name);
    if (index < 0) missing.push_back(name);
    return index;
  };
  BodyJoints body;
  body.hips = find("Hips");
  body.lower_back = find("LowerBack");
  body.spine = find("Spine");
  body.spine1 = find("Spine1");
  body.neck = find("Neck");
  body.neck1 = find("Neck1");
  body.head = find("Head");
  for (int side = 0; side < 2; ++side) {
    const std::string prefix = side == 0 ? "Left" : "Right";
    body.legs[side] = {find(prefix + "UpLeg"), find(prefix + "Leg"), find(prefix + "Foot"), find(prefix + "ToeBase")};
    body.arms[side] = {find(prefix + "Shoulder"), find(prefix + "Arm"), find(prefix + "ForeArm"),
                       find(prefix + "Hand")};
  }
  if (!missing.empty()) {
    std::string list;
    for (const std::string& name : missing) list += (list.empty() ? "" : ", ") + name;
    throw core::Error("procedural motion: the skeleton has no joint " + list + " (it needs the CMU joint names)");
  }
  return body;
}

void SetBallAngles(const core::Skeleton& skeleton, int joint, Side side, const Eigen::Vector3d& xyz_rad,
                   core::Pose& pose) {
  const core::Joint& spec = skeleton.joint(joint);
  Eigen::Vector3d xyz = xyz_rad;
  if (side == Side::kRight) {
    xyz.y() = -xyz.y();
    xyz.z() = -xyz.z();
  }
  Eigen::Vector3d in_order;
  for (int i = 0; i < 3; ++i) in_order[i] = xyz[core::EulerAxis(spec.limits.order, i)];
  pose.local_rotations[joint] = core::QuaternionFromEuler(spec.limits.order, in_order);
}

void SetJointAngles(const core::Skeleton& skeleton, int joint, double angle_a_rad, double angle_b_rad,
                    core::Pose& pose) {
  pose.local_rotations[joint] =
      RotationFromJointAngles(skeleton.joint(joint), Eigen::Vector3d(angle_a_rad, angle_b_rad, 0.0));
}

}  // namespace opticap::synthetic
