#include "opticap/synthetic/subject_pose.h"

#include "opticap/core/forward_kinematics.h"

namespace opticap::synthetic {

PosedSubject PoseSubject(const Subject& subject, const core::Pose& pose) {
  const core::WorldPose world = core::ForwardKinematics(subject.skeleton, pose);
  PosedSubject posed;
  posed.world_from_joint.reserve(world.world_from_joint.size());
  for (std::size_t i = 0; i < world.world_from_joint.size(); ++i) {
    posed.world_from_joint.push_back({world.world_from_joint[i], world.joint_in_world[i]});
  }
  posed.markers_in_world.reserve(subject.marker_set.markers.size());
  for (const core::MarkerAttachment& marker : subject.marker_set.markers) {
    posed.markers_in_world.push_back(posed.world_from_joint[marker.joint] * marker.offset_in_joint);
  }
  posed.capsules_in_world.reserve(subject.capsules.size());
  for (const BodyCapsule& capsule : subject.capsules) {
    const core::Rigid3& world_from_joint = posed.world_from_joint[capsule.joint];
    posed.capsules_in_world.push_back(
        {world_from_joint * capsule.a_in_joint, world_from_joint * capsule.b_in_joint, capsule.radius_m});
  }
  return posed;
}

core::MarkerTrajectories MarkerTrajectoriesFromMotion(const Subject& subject, const core::Motion& motion) {
  std::vector<std::string> names;
  names.reserve(subject.marker_set.markers.size());
  for (const core::MarkerAttachment& marker : subject.marker_set.markers) names.push_back(marker.name);
  core::MarkerTrajectories trajectories(std::move(names), motion.FrameCount(), motion.rate_hz, 1);
  for (int frame = 0; frame < motion.FrameCount(); ++frame) {
    const PosedSubject posed = PoseSubject(subject, motion.frames[frame]);
    for (int marker = 0; marker < trajectories.MarkerCount(); ++marker) {
      core::MarkerSample& sample = trajectories.At(frame, marker);
      sample.p_in_world = posed.markers_in_world[marker];
      sample.residual_m = 0.0;
      sample.camera_mask = 0;
      sample.state = core::SampleState::kMeasured;
    }
  }
  return trajectories;
}

}  // namespace opticap::synthetic
