#include "jump_motion.h"

#include <cmath>
#include <numbers>

#include "body_joints.h"
#include "leg_placement.h"
#include "motion_curves.h"

namespace opticap::synthetic {
namespace {

constexpr double kJumpTemplateHeightM = 1.75;
constexpr double kGravity = 9.81;

// Phase boundaries (seconds into the cycle).
constexpr double kCrouchStart = 0.15;
constexpr double kCrouchEnd = 0.55;
constexpr double kHeelRise = 0.66;
constexpr double kTakeOff = 0.80;
constexpr double kHeelDown = 0.12;    // after landing, the heels are down
constexpr double kAbsorb = 0.30;      // after landing, the deepest point
constexpr double kStandAgain = 1.85;  // upright; still until the cycle ends
constexpr double kArmsBack = 0.45;     // the arms swing back until here,
constexpr double kArmsForward = 0.45;  // then forward
constexpr double kArmsUp = 0.85;       // and are up (held through the flight)

// Lengths for a subject of kJumpTemplateHeightM.
constexpr double kCrouchDropM = 0.24;
constexpr double kCrouchBackM = 0.15;
constexpr double kLandDropM = 0.15;
constexpr double kLandBackM = 0.08;
constexpr double kTakeOffKneeMarginM = 0.02;
constexpr double kSoftKneesM = 0.003;  // standing: the pelvis this much below straight legs
constexpr double kTakeOffPitchRad = 40 * kDeg;

// A quantity held at `rest`, going to `crouch` for the countermovement, to
// `push` at take-off, held through the flight, `land` when deepest after
// landing and back to `rest`.
double Profile(double t, double flight_end, double rest, double crouch, double push, double land) {
  if (t < kCrouchStart) return rest;
  if (t < kCrouchEnd) return Lerp(rest, crouch, Smoothstep((t - kCrouchStart) / (kCrouchEnd - kCrouchStart)));
  if (t < kTakeOff) return Lerp(crouch, push, Smoothstep((t - kCrouchEnd) / (kTakeOff - kCrouchEnd)));
  if (t < flight_end) return push;
  if (t < flight_end + kAbsorb) return Lerp(push, land, Smoothstep((t - flight_end) / kAbsorb));
  if (t < kStandAgain) {
    return Lerp(land, rest, Smoothstep((t - flight_end - kAbsorb) / (kStandAgain - flight_end - kAbsorb)));
  }
  return rest;
}

}  // namespace

core::Pose JumpPoseAt(const Subject& subject, double time_s) {
  const core::Skeleton& skeleton = subject.skeleton;
  const BodyJoints body = FindBodyJoints(skeleton);
  const double scale = subject.height_m / kJumpTemplateHeightM;
  const double t = Fraction(time_s / kJumpCycleS) * kJumpCycleS;

  const double take_off_speed = std::sqrt(2.0 * kGravity * kJumpFlightHeightM);
  const double flight_time = 2.0 * take_off_speed / kGravity;
  const double landing = kTakeOff + flight_time;

  FootGeometry feet[2];
  for (int side = 0; side < 2; ++side) feet[side] = FootGeometryOf(subject, body.legs[side]);

  // Heel rise before take-off and after landing (the toes touch first).
  double pitch = 0.0;
  if (t >= kHeelRise && t < kTakeOff) {
    pitch = kTakeOffPitchRad * Smoothstep((t - kHeelRise) / (kTakeOff - kHeelRise));
  } else if (t >= kTakeOff && t < landing) {
    pitch = kTakeOffPitchRad;
  } else if (t >= landing && t < landing + kHeelDown) {
    pitch = kTakeOffPitchRad * (1.0 - Smoothstep((t - landing) / kHeelDown));
  }

  // Pelvis height: smooth on the floor, ballistic in the air.
  const double rest_z = skeleton.joint(body.hips).offset_in_parent.z() - scale * kSoftKneesM;
  const double crouch_z = rest_z - scale * kCrouchDropM;
  const double land_z = rest_z - scale * kLandDropM;
  // Feet under the hips, where the T-pose has them.
  const Eigen::Vector2d left_xy(skeleton.joint(body.legs[0].hip).offset_in_parent.x(), 0.0);
  const double heel_up_lift =
      FootOnFloor(feet[0], left_xy, 0.0, kTakeOffPitchRad).ankle_in_world.z() - feet[0].ankle_height_m;
  const double take_off_z = rest_z + heel_up_lift - scale * kTakeOffKneeMarginM;
  double z = rest_z;
  if (t < kCrouchStart) {
    z = rest_z;
  } else if (t < kCrouchEnd) {
    z = Hermite(rest_z, 0.0, crouch_z, 0.0, kCrouchEnd - kCrouchStart, t - kCrouchStart);
  } else if (t < kTakeOff) {
    z = Hermite(crouch_z, 0.0, take_off_z, take_off_speed, kTakeOff - kCrouchEnd, t - kCrouchEnd);
  } else if (t < landing) {
    const double tau = t - kTakeOff;
    z = take_off_z + take_off_speed * tau - 0.5 * kGravity * tau * tau;
  } else if (t < landing + kAbsorb) {
    z = Hermite(take_off_z, -take_off_speed, land_z, 0.0, kAbsorb, t - landing);
  } else if (t < kStandAgain) {
    z = Hermite(land_z, 0.0, rest_z, 0.0, kStandAgain - landing - kAbsorb, t - landing - kAbsorb);
  }
  const double back = scale * Profile(t, landing, 0.0, kCrouchBackM, 0.0, kLandBackM);
  const double tilt = Profile(t, landing, 0.0, 20 * kDeg, 0.0, 12 * kDeg);

  core::Pose pose = core::Pose::Reference(skeleton);
  core::Rigid3 world_from_hips;
  world_from_hips.rotation = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX());
  world_from_hips.translation = {0.0, back, z};
  pose.local_rotations[body.hips] = world_from_hips.rotation;
  pose.local_translations[body.hips] = world_from_hips.translation;

  const double airborne = t >= kTakeOff && t < landing ? z - take_off_z : 0.0;
  for (int side = 0; side < 2; ++side) {
    const Eigen::Vector2d xy(skeleton.joint(body.legs[side].hip).offset_in_parent.x(), 0.0);
    FootPlacement foot = FootOnFloor(feet[side], xy, 0.0, pitch);
    foot.ankle_in_world.z() += airborne;
    PlaceLeg(subject, body.legs[side], world_from_hips, foot, pose);
  }

  // Trunk bends over the crouch; the head keeps looking ahead.
  const double trunk = Profile(t, landing, 0.0, 24 * kDeg, -4 * kDeg, 15 * kDeg);
  SetBallAngles(skeleton, body.lower_back, {0.4 * trunk, 0.0, 0.0}, pose);
  SetBallAngles(skeleton, body.spine, {0.35 * trunk, 0.0, 0.0}, pose);
  SetBallAngles(skeleton, body.spine1, {0.25 * trunk, 0.0, 0.0}, pose);
  SetBallAngles(skeleton, body.neck, {-0.5 * (trunk + tilt), 0.0, 0.0}, pose);
  SetBallAngles(skeleton, body.head, {-0.3 * (trunk + tilt), 0.0, 0.0}, pose);

  // Arms: back in the crouch, forward and up for the push, down to land.
  double arm = -5 * kDeg;
  if (t >= kCrouchStart && t < kArmsForward) {
    arm = Lerp(-5 * kDeg, 40 * kDeg, Smoothstep((t - kCrouchStart) / (kArmsBack - kCrouchStart)));
  } else if (t >= kArmsForward && t < landing) {
    arm = Lerp(40 * kDeg, -60 * kDeg, Smoothstep((t - kArmsForward) / (kArmsUp - kArmsForward)));
  } else if (t >= landing) {
    arm = Profile(t, landing, -5 * kDeg, 0.0, -60 * kDeg, -25 * kDeg);
  }
  const double elbow = Profile(t, landing, 12 * kDeg, 20 * kDeg, 15 * kDeg, 30 * kDeg);
  for (int side = 0; side < 2; ++side) {
    const ArmJoints& joints = body.arms[side];
    SetBallAngles(skeleton, joints.shoulder, static_cast<Side>(side), {0.0, 80 * kDeg, arm}, pose);
    SetJointAngles(skeleton, joints.elbow, elbow, 0.0, pose);
  }
  return pose;
}

}  // namespace opticap::synthetic
