#include "leg_placement.h"

#include <algorithm>
#include <cmath>

#include "opticap/core/error.h"
#include "opticap/core/forward_kinematics.h"
#include "opticap/synthetic/joint_angles.h"

namespace opticap::synthetic {
namespace {

// The bone from a joint to its child, which must point straight down in the
// T-pose for the construction below.
double DownwardBoneLength(const core::Skeleton& skeleton, int child) {
  const Eigen::Vector3d& offset = skeleton.joint(child).offset_in_parent;
  const double length = offset.norm();
  if (!(length > 0.0) || std::abs(offset.x()) > 1e-9 * length || std::abs(offset.y()) > 1e-9 * length ||
      offset.z() >= 0.0) {
    throw core::Error("leg placement: joint '" + skeleton.joint(child).name +
                      "' must hang straight below its parent in the T-pose");
  }
  return length;
}

}  // namespace

FootGeometry FootGeometryOf(const Subject& subject, const LegJoints& leg) {
  const core::WorldPose rest = core::ForwardKinematics(subject.skeleton, core::Pose::Reference(subject.skeleton));
  FootGeometry foot;
  foot.ankle_height_m = rest.joint_in_world[leg.ankle].z();
  foot.toe_in_foot = subject.skeleton.joint(leg.toe).offset_in_parent;
  const BodyCapsule* capsule = nullptr;
  for (const BodyCapsule& candidate : subject.capsules) {
    if (candidate.joint == leg.ankle) {
      capsule = &candidate;
      break;
    }
  }
  if (capsule == nullptr) {
    throw core::Error("leg placement: joint '" + subject.skeleton.joint(leg.ankle).name + "' has no capsule");
  }
  // The centre of the back end (larger y: the subject faces −y): turning
  // about it keeps the heel's rounded end on the floor.
  foot.heel_in_foot = capsule->a_in_joint.y() > capsule->b_in_joint.y() ? capsule->a_in_joint : capsule->b_in_joint;
  return foot;
}

FootPlacement FootOnFloor(const FootGeometry& foot, const Eigen::Vector2d& ankle_xy, double yaw_rad,
                          double pitch_rad) {
  const Eigen::Quaterniond yaw(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond world_from_foot = yaw * Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitX());
  const Eigen::Vector3d flat_ankle(ankle_xy.x(), ankle_xy.y(), foot.ankle_height_m);
  const Eigen::Vector3d& pivot_in_foot = pitch_rad > 0.0 ? foot.toe_in_foot : foot.heel_in_foot;
  const Eigen::Vector3d pivot_in_world = flat_ankle + yaw * pivot_in_foot;
  FootPlacement placement;
  placement.world_from_foot = world_from_foot;
  placement.ankle_in_world = pivot_in_world - world_from_foot * pivot_in_foot;
  placement.toe_angle_rad = -std::max(pitch_rad, 0.0);
  return placement;
}

namespace {

// Hip and knee rotations putting the ankle at ankle_in_world, the knee
// bending in the plane square to `back`; returns the shank's world rotation
// and, through `miss`, by how much the ankle falls short.
Eigen::Quaterniond PlaceHipAndKnee(const Subject& subject, const LegJoints& leg, const core::Rigid3& world_from_hips,
                                   const Eigen::Vector3d& ankle_in_world, const Eigen::Vector3d& back,
                                   core::Pose& pose, double& miss) {
  const core::Skeleton& skeleton = subject.skeleton;
  const double thigh = DownwardBoneLength(skeleton, leg.knee);
  const double shank = DownwardBoneLength(skeleton, leg.ankle);

  const Eigen::Vector3d hip_in_world = world_from_hips * skeleton.joint(leg.hip).offset_in_parent;
  const Eigen::Vector3d hip_to_ankle = ankle_in_world - hip_in_world;
  const double distance = hip_to_ankle.norm();
  const double reach = std::clamp(distance, std::abs(thigh - shank) + 1e-6, (thigh + shank) * (1.0 - 1e-9));
  miss = std::max(distance - reach, 0.0);
  const Eigen::Vector3d along = hip_to_ankle / distance;

  // The knee's axis: square to the hip–ankle line and to `back`, pointing to
  // the subject's left (the T-pose gives +x).
  Eigen::Vector3d knee_axis = along.cross(back);
  if (knee_axis.norm() < 1e-6) knee_axis = world_from_hips.rotation * Eigen::Vector3d::UnitX();
  knee_axis.normalize();
  const Eigen::Vector3d forward = along.cross(knee_axis);

  // Triangle hip–knee–ankle: the knee's flexion and the thigh's angle ahead
  // of the hip–ankle line.
  const double cos_knee = (reach * reach - thigh * thigh - shank * shank) / (2.0 * thigh * shank);
  const double knee_flexion = std::acos(std::clamp(cos_knee, -1.0, 1.0));
  const double cos_thigh = (thigh * thigh + reach * reach - shank * shank) / (2.0 * thigh * reach);
  const double thigh_angle = std::acos(std::clamp(cos_thigh, -1.0, 1.0));
  const Eigen::Vector3d thigh_down = std::cos(thigh_angle) * along + std::sin(thigh_angle) * forward;

  Eigen::Matrix3d world_from_thigh;
  world_from_thigh.col(0) = knee_axis;
  world_from_thigh.col(2) = -thigh_down;
  world_from_thigh.col(1) = world_from_thigh.col(2).cross(knee_axis);
  const Eigen::Quaterniond thigh_rotation(world_from_thigh);

  pose.local_rotations[leg.hip] = (world_from_hips.rotation.conjugate() * thigh_rotation).normalized();
  pose.local_rotations[leg.knee] =
      RotationFromJointAngles(skeleton.joint(leg.knee), Eigen::Vector3d(knee_flexion, 0.0, 0.0));
  return thigh_rotation * pose.local_rotations[leg.knee];
}

}  // namespace

double PlaceLeg(const Subject& subject, const LegJoints& leg, const core::Rigid3& world_from_hips,
                const FootPlacement& foot, core::Pose& pose) {
  double miss = 0.0;
  const Eigen::Vector3d back = foot.world_from_foot * Eigen::Vector3d::UnitY();
  const Eigen::Quaterniond shank_rotation =
      PlaceHipAndKnee(subject, leg, world_from_hips, foot.ankle_in_world, back, pose, miss);
  // With the knee axis square to the foot's length the ankle's rotation is
  // one a universal joint makes; the decomposition only removes rounding.
  const core::Joint& ankle = subject.skeleton.joint(leg.ankle);
  pose.local_rotations[leg.ankle] =
      RotationFromJointAngles(ankle, JointAnglesFromRotation(ankle, shank_rotation.conjugate() * foot.world_from_foot));
  pose.local_rotations[leg.toe] =
      RotationFromJointAngles(subject.skeleton.joint(leg.toe), Eigen::Vector3d(foot.toe_angle_rad, 0.0, 0.0));
  return miss;
}

double PlaceLegWithAnkleAngles(const Subject& subject, const LegJoints& leg, const core::Rigid3& world_from_hips,
                               const Eigen::Vector3d& ankle_in_world, const Eigen::Vector3d& knee_plane_back,
                               const Eigen::Vector2d& ankle_angles_rad, double toe_angle_rad, core::Pose& pose) {
  double miss = 0.0;
  PlaceHipAndKnee(subject, leg, world_from_hips, ankle_in_world, knee_plane_back, pose, miss);
  pose.local_rotations[leg.ankle] = RotationFromJointAngles(
      subject.skeleton.joint(leg.ankle), Eigen::Vector3d(ankle_angles_rad.x(), ankle_angles_rad.y(), 0.0));
  pose.local_rotations[leg.toe] =
      RotationFromJointAngles(subject.skeleton.joint(leg.toe), Eigen::Vector3d(toe_angle_rad, 0.0, 0.0));
  return miss;
}

}  // namespace opticap::synthetic
