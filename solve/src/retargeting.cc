#include "opticap/solve/retargeting.h"

#include <algorithm>
#include <string>
#include <vector>

#include "opticap/core/error.h"
#include "opticap/core/forward_kinematics.h"
#include "opticap/core/rotation_fit.h"
#include "opticap/core/shortest_arc.h"

namespace opticap::solve {
namespace {

// The proper rotation G minimising Σ |G · from_i − to_i|² over unit
// directions; for a single pair the smallest rotation between them.
Eigen::Quaterniond RotationBetween(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to) {
  if (from.size() == 1) return core::ShortestArcRotation(from[0], to[0]);
  std::vector<Eigen::Vector3d> from_directions, to_directions;
  for (std::size_t i = 0; i < from.size(); ++i) {
    from_directions.push_back(from[i].normalized());
    to_directions.push_back(to[i].normalized());
  }
  return core::RotationFit(from_directions, to_directions);
}

std::vector<int> MatchJoints(const core::Skeleton& a, const core::Skeleton& b, const JointMap& map) {
  std::vector<int> a_of_b(b.JointCount(), -1);
  if (map.a_to_b.empty()) {
    for (int j = 0; j < b.JointCount(); ++j) a_of_b[j] = a.FindJoint(b.joint(j).name);
    return a_of_b;
  }
  std::vector<bool> a_taken(a.JointCount(), false);
  for (const auto& [a_name, b_name] : map.a_to_b) {
    const int in_a = a.FindJoint(a_name);
    const int in_b = b.FindJoint(b_name);
    if (in_a < 0) throw core::Error("retargeting: joint map names '" + a_name + "', which the source skeleton lacks");
    if (in_b < 0) throw core::Error("retargeting: joint map names '" + b_name + "', which the target skeleton lacks");
    if (a_of_b[in_b] >= 0 || a_taken[in_a]) {
      throw core::Error("retargeting: joint map maps '" + a_name + "' or '" + b_name + "' twice");
    }
    a_of_b[in_b] = in_a;
    a_taken[in_a] = true;
  }
  return a_of_b;
}

}  // namespace

Retargeting MakeRetargeting(const core::Skeleton& a, const core::Skeleton& b, const JointMap& map) {
  if (a.JointCount() == 0 || b.JointCount() == 0) throw core::Error("retargeting: a skeleton has no joint");
  Retargeting retargeting;
  retargeting.a_of_b = MatchJoints(a, b, map);
  if (retargeting.a_of_b[0] != 0) throw core::Error("retargeting: the roots are not mapped to each other");
  const core::WorldPose a_rest = core::ForwardKinematics(a, core::Pose::Reference(a));
  const core::WorldPose b_rest = core::ForwardKinematics(b, core::Pose::Reference(b));
  retargeting.b_from_a_rest.assign(b.JointCount(), Eigen::Quaterniond::Identity());
  for (int j = 0; j < b.JointCount(); ++j) {
    const int in_a = retargeting.a_of_b[j];
    std::vector<Eigen::Vector3d> from, to;
    if (in_a >= 0) {
      for (const int child : b.Children(j)) {
        const int child_in_a = retargeting.a_of_b[child];
        if (child_in_a < 0) continue;
        const Eigen::Vector3d a_bone = a_rest.joint_in_world[child_in_a] - a_rest.joint_in_world[in_a];
        const Eigen::Vector3d b_bone = b_rest.joint_in_world[child] - b_rest.joint_in_world[j];
        if (a_bone.norm() <= 0.0 || b_bone.norm() <= 0.0) continue;
        from.push_back(a_bone.normalized());
        to.push_back(b_bone.normalized());
      }
    }
    const int parent = b.joint(j).parent;
    retargeting.b_from_a_rest[j] = !from.empty()  ? RotationBetween(from, to)
                                   : parent >= 0 ? retargeting.b_from_a_rest[parent]
                                                 : Eigen::Quaterniond::Identity();
  }
  // How high the root stands above the lowest joint (the feet) at rest.
  const auto root_height = [](const core::WorldPose& rest) {
    double lowest = rest.joint_in_world[0].z();
    for (const Eigen::Vector3d& joint : rest.joint_in_world) lowest = std::min(lowest, joint.z());
    return rest.joint_in_world[0].z() - lowest;
  };
  const double a_height = root_height(a_rest);
  const double b_height = root_height(b_rest);
  retargeting.root_scale = a_height > 0.0 && b_height > 0.0 ? b_height / a_height : 1.0;
  return retargeting;
}

core::Motion Retarget(const core::Skeleton& a, const core::Motion& motion, const core::Skeleton& b,
                      const Retargeting& retargeting) {
  core::Motion out;
  out.rate_hz = motion.rate_hz;
  out.frames.reserve(motion.frames.size());
  for (const core::Pose& pose_a : motion.frames) {
    if (static_cast<int>(pose_a.local_rotations.size()) != a.JointCount()) {
      throw core::Error("retargeting: a pose of " + std::to_string(pose_a.local_rotations.size()) +
                        " rotations for a source skeleton of " + std::to_string(a.JointCount()) + " joints");
    }
    // World orientations: W_i^B = W_a(i)^A · G_iᵀ, or the parent's for a
    // joint of B without a joint of A (so joints of A between two mapped
    // ones still count); then R_i^B = W_p(i)^Bᵀ · W_i^B.
    const core::WorldPose world_a = core::ForwardKinematics(a, pose_a);
    std::vector<Eigen::Quaterniond> world_b(b.JointCount());
    core::Pose pose_b = core::Pose::Reference(b);
    for (int j = 0; j < b.JointCount(); ++j) {
      const int parent = b.joint(j).parent;
      const int in_a = retargeting.a_of_b[j];
      world_b[j] = in_a >= 0 ? world_a.world_from_joint[in_a] * retargeting.b_from_a_rest[j].conjugate()
                             : world_b[parent];
      pose_b.local_rotations[j] =
          parent >= 0 ? (world_b[parent].conjugate() * world_b[j]).normalized() : world_b[j].normalized();
    }
    pose_b.local_translations[0] = retargeting.root_scale * pose_a.local_translations[0];
    out.frames.push_back(std::move(pose_b));
  }
  return out;
}

}  // namespace opticap::solve
