#pragma once
// A subject in a pose: every joint's frame, marker and capsule in the world,
// by forward kinematics (core/forward_kinematics.h).

#include <vector>

#include <Eigen/Core>

#include "opticap/core/motion.h"
#include "opticap/core/rigid3.h"
#include "opticap/core/trajectories.h"
#include "opticap/synthetic/capsule.h"
#include "opticap/synthetic/subject.h"

namespace opticap::synthetic {

struct PosedSubject {
  std::vector<core::Rigid3> world_from_joint;     // per skeleton joint
  std::vector<Eigen::Vector3d> markers_in_world;  // per marker of the marker set
  std::vector<Capsule> capsules_in_world;         // per Subject::capsules entry
};

// Throws core::Error when the pose does not fit the skeleton.
PosedSubject PoseSubject(const Subject& subject, const core::Pose& pose);

// The markers' exact trajectories over a motion: names from the marker set,
// rate from the motion, first frame 1; every sample kMeasured with residual
// 0 and camera mask 0, in metres.
core::MarkerTrajectories MarkerTrajectoriesFromMotion(const Subject& subject, const core::Motion& motion);

}  // namespace opticap::synthetic
