#pragma once
// Putting a foot where a procedural motion wants it: the foot's pose on or
// above the floor, and the hip, knee, ankle and toe rotations that reach it
// from a given pelvis (analytic two-bone inverse kinematics).
//
// Feet are placed by their ankle joint: world_from_foot is the ankle joint's
// world rotation Q_ankle. A foot with yaw ψ and pitch θ has
//   Q_ankle = Rz(ψ) · Rx(θ),
// θ > 0 lifting the heel (the foot turning about the toe joint, the ball of
// the foot) and θ < 0 lifting the toes (turning about the centre of the
// heel's rounded end, which keeps that end on the floor). A yaw ψ turns the subject's forward −Y to (sin ψ, −cos ψ).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "body_joints.h"
#include "opticap/core/motion.h"
#include "opticap/core/rigid3.h"
#include "opticap/synthetic/subject.h"

namespace opticap::synthetic {

struct FootPlacement {
  Eigen::Quaterniond world_from_foot = Eigen::Quaterniond::Identity();  // Q of the ankle joint
  Eigen::Vector3d ankle_in_world = Eigen::Vector3d::Zero();
  double toe_angle_rad = 0.0;  // the toe hinge's angle
};

// A foot's shape as the floor sees it, in the ankle joint's frame.
struct FootGeometry {
  double ankle_height_m = 0.0;    // ankle above the floor with the foot flat
  Eigen::Vector3d toe_in_foot;    // the toe joint (ball of the foot)
  Eigen::Vector3d heel_in_foot;   // centre of the heel's rounded end
};

// From the T-pose: the toe joint's offset and the centre of the back end of
// the foot's capsule. Throws core::Error when the foot has no capsule.
FootGeometry FootGeometryOf(const Subject& subject, const LegJoints& leg);

// The foot with its ankle above ankle_xy when flat, yaw ψ, pitched by θ
// about the pivot its sign selects; the toes stay flat on the floor while
// the heel is up (toe angle −θ).
FootPlacement FootOnFloor(const FootGeometry& foot, const Eigen::Vector2d& ankle_xy, double yaw_rad,
                          double pitch_rad);

// Sets the leg's local rotations in `pose` so that its ankle joint takes
// foot.world_from_foot and foot.ankle_in_world, with the pelvis (the hip's
// parent) at world_from_hips. The knee bends in the plane through the hip
// and ankle that is square to the foot's length, which makes the ankle's
// rotation one a universal joint can make. Returns by how much the ankle
// misses its target (metres; 0 unless it is out of reach).
double PlaceLeg(const Subject& subject, const LegJoints& leg, const core::Rigid3& world_from_hips,
                const FootPlacement& foot, core::Pose& pose);

// The same for a foot in the air whose ankle angles are given instead of its
// orientation: the ankle joint goes to ankle_in_world, the knee bends in the
// plane square to knee_plane_back (a direction along the foot, heel-wards),
// the ankle takes the universal angles (α, β) and the toes toe_angle_rad.
double PlaceLegWithAnkleAngles(const Subject& subject, const LegJoints& leg, const core::Rigid3& world_from_hips,
                               const Eigen::Vector3d& ankle_in_world, const Eigen::Vector3d& knee_plane_back,
                               const Eigen::Vector2d& ankle_angles_rad, double toe_angle_rad, core::Pose& pose);

}  // namespace opticap::synthetic
