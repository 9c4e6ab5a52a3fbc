#pragma once
// The joints of a CMU-like subject (subject.h) by role, and setting their
// angles on a pose the way the procedural motions describe them.

#include <array>

#include <Eigen/Core>

#include "opticap/core/motion.h"
#include "opticap/core/skeleton.h"

namespace opticap::synthetic {

enum class Side { kLeft = 0, kRight = 1 };

struct LegJoints {
  int hip = -1;    // *UpLeg
  int knee = -1;   // *Leg
  int ankle = -1;  // *Foot
  int toe = -1;    // *ToeBase
};

struct ArmJoints {
  int clavicle = -1;  // *Shoulder
  int shoulder = -1;  // *Arm
  int elbow = -1;     // *ForeArm
  int wrist = -1;     // *Hand
};

struct BodyJoints {
  int hips = -1;
  int lower_back = -1;
  int spine = -1;
  int spine1 = -1;
  int neck = -1;
  int neck1 = -1;
  int head = -1;
  std::array<LegJoints, 2> legs;  // indexed by Side
  std::array<ArmJoints, 2> arms;

  const LegJoints& leg(Side side) const { return legs[static_cast<int>(side)]; }
  const ArmJoints& arm(Side side) const { return arms[static_cast<int>(side)]; }
};

// Throws core::Error naming the joints the skeleton lacks.
BodyJoints FindBodyJoints(const core::Skeleton& skeleton);

// A ball joint's angles about its own x, y and z axes (radians, in the
// joint's limits order), given as for the left side: on the right side the
// y and z angles are negated, so that the same numbers mean the mirrored
// movement.
void SetBallAngles(const core::Skeleton& skeleton, int joint, Side side, const Eigen::Vector3d& xyz_rad,
                   core::Pose& pose);
inline void SetBallAngles(const core::Skeleton& skeleton, int joint, const Eigen::Vector3d& xyz_rad,
                          core::Pose& pose) {
  SetBallAngles(skeleton, joint, Side::kLeft, xyz_rad, pose);
}

// A hinge's angle or a universal joint's two angles, in the joint's own
// convention (joint_angles.h); the subject's axes already mirror.
void SetJointAngles(const core::Skeleton& skeleton, int joint, double angle_a_rad, double angle_b_rad,
                    core::Pose& pose);

}  // namespace opticap::synthetic
