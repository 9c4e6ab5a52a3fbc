#include "gait_motion.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "body_joints.h"
#include "leg_placement.h"
#include "motion_curves.h"
#include "opticap/synthetic/joint_angles.h"
#include "opticap/synthetic/procedural_motion.h"

namespace opticap::synthetic {
namespace {

constexpr double kGaitTemplateHeightM = 1.75;  // the height the lengths below are for
// Swing: the ankle reaches its mid-swing angle at this fraction of it.
constexpr double kMidSwing = 0.45;
// The pelvis is kept low enough that each hip is within this fraction of
// the straight leg's length from its ankle (the knee bent at least ~7°),
// by a smooth minimum this wide.
constexpr double kReachFraction = 0.998;
constexpr double kSmoothMinWidthM = 0.01;

// min(a, b), rounded over a width of about `width`; never above min(a, b).
double SmoothMin(double a, double b, double width) {
  return 0.5 * (a + b - std::sqrt((a - b) * (a - b) + width * width));
}

// One gait's shape. Phases are fractions of a stride from the foot's heel
// strike; lengths in metres for a subject of kGaitTemplateHeightM.
struct GaitStyle {
  double reference_speed_m_per_s;
  double step_per_height;     // step length / height at the reference speed
  double stance;              // the foot is on the floor over [0, stance)
  double heel_rocker_end;     // the foot rolls down onto its sole until here,
  double heel_off;            // is flat until here, then turns about the ball of the foot
  double strike_pitch_rad;    // foot pitch at heel strike (toes up: < 0)
  double toe_off_pitch_rad;   // foot pitch at toe-off (heel up: > 0)
  double strike_ahead_steps;  // heel contact ahead of the pelvis at heel strike, in steps
  double pelvis_drop_m;       // mean pelvis height below the standing one
  double bob_m;               // vertical amplitude, twice per stride
  bool lowest_at_mid_stance;  // jog: low in stance, high in flight; walk: the opposite
  double sway_m;              // towards the stance foot
  double foot_offset_m;       // footprints' distance from the path, each side
  double clearance_m;         // extra ankle lift in mid-swing
  double swing_ankle_rad;     // ankle angle in mid-swing (dorsiflexed: < 0)
  double pelvis_rotation_rad;
  double pelvis_obliquity_rad;
  double trunk_lean_rad;
  double arm_elevation_rad;  // shoulder y: 90° hangs the arm down
  double arm_swing_rad;
  double arm_bias_rad;  // mean shoulder flexion (−) or extension (+)
  double elbow_rad;
  double elbow_swing_rad;
};

GaitStyle StyleOf(Gait gait) {
  if (gait == Gait::kWalk) {
    GaitStyle walk;
    walk.reference_speed_m_per_s = kDefaultWalkSpeedMPerS;
    walk.step_per_height = 0.37;
    walk.stance = 0.60;
    walk.heel_rocker_end = 0.08;
    walk.heel_off = 0.38;
    walk.strike_pitch_rad = -15 * kDeg;
    walk.toe_off_pitch_rad = 55 * kDeg;
    walk.strike_ahead_steps = 0.45;
    walk.pelvis_drop_m = 0.035;
    walk.bob_m = 0.015;
    walk.lowest_at_mid_stance = false;
    walk.sway_m = 0.02;
    walk.foot_offset_m = 0.08;
    walk.clearance_m = 0.03;
    walk.swing_ankle_rad = -8 * kDeg;
    walk.pelvis_rotation_rad = 5 * kDeg;
    walk.pelvis_obliquity_rad = 3 * kDeg;
    walk.trunk_lean_rad = 2 * kDeg;
    walk.arm_elevation_rad = 80 * kDeg;
    walk.arm_swing_rad = 18 * kDeg;
    walk.arm_bias_rad = -4 * kDeg;
    walk.elbow_rad = 15 * kDeg;
    walk.elbow_swing_rad = 15 * kDeg;
    return walk;
  }
  GaitStyle jog;
  jog.reference_speed_m_per_s = kDefaultJogSpeedMPerS;
  jog.step_per_height = 0.46;
  jog.stance = 0.38;
  jog.heel_rocker_end = 0.04;
  jog.heel_off = 0.20;
  jog.strike_pitch_rad = -5 * kDeg;
  jog.toe_off_pitch_rad = 50 * kDeg;
  jog.strike_ahead_steps = 0.30;
  jog.pelvis_drop_m = 0.05;
  jog.bob_m = 0.02;
  jog.lowest_at_mid_stance = true;
  jog.sway_m = 0.015;
  jog.foot_offset_m = 0.06;
  jog.clearance_m = 0.20;
  jog.swing_ankle_rad = -5 * kDeg;
  jog.pelvis_rotation_rad = 7 * kDeg;
  jog.pelvis_obliquity_rad = 4 * kDeg;
  jog.trunk_lean_rad = 7 * kDeg;
  jog.arm_elevation_rad = 78 * kDeg;
  jog.arm_swing_rad = 30 * kDeg;
  jog.arm_bias_rad = -10 * kDeg;
  jog.elbow_rad = 80 * kDeg;
  jog.elbow_swing_rad = 15 * kDeg;
  return jog;
}

// The path: a circle of radius R around the origin, walked anticlockwise
// from (R, 0); arc length s. The subject's yaw (leg_placement.h) faces the
// tangent.
struct CirclePath {
  double radius_m;

  Eigen::Vector2d At(double s, double offset_to_left_m = 0.0) const {
    const double angle = s / radius_m;
    return (radius_m - offset_to_left_m) * Eigen::Vector2d(std::cos(angle), std::sin(angle));
  }
  double Yaw(double s) const { return s / radius_m + std::numbers::pi; }
};

struct Footprint {
  Eigen::Vector2d ankle_xy;
  double yaw_rad;
};

class GaitModel {
 public:
  GaitModel(const Subject& subject, const GaitSettings& settings)
      : subject_(subject),
        body_(FindBodyJoints(subject.skeleton)),
        style_(StyleOf(settings.gait)),
        path_{settings.path_radius_m},
        speed_(settings.speed_m_per_s),
        scale_(subject.height_m / kGaitTemplateHeightM) {
    const double relative_speed = speed_ / style_.reference_speed_m_per_s;
    step_m_ = style_.step_per_height * subject.height_m * std::sqrt(relative_speed);
    // Faster gaits spend less of the stride on the floor.
    if (settings.gait == Gait::kWalk) {
      const double shift = -0.05 * (speed_ - style_.reference_speed_m_per_s);
      style_.stance += shift;
      style_.heel_off += shift;
    } else {
      const double factor = 1.0 / std::sqrt(relative_speed);
      style_.stance *= factor;
      style_.heel_off *= factor;
      style_.heel_rocker_end *= factor;
    }
    stride_s_ = 2.0 * step_m_ / speed_;
    for (int side = 0; side < 2; ++side) feet_[side] = FootGeometryOf(subject, body_.legs[side]);
    const core::Skeleton& skeleton = subject.skeleton;
    leg_length_m_ = skeleton.joint(body_.legs[0].knee).offset_in_parent.norm() +
                    skeleton.joint(body_.legs[0].ankle).offset_in_parent.norm();
  }

  core::Pose PoseAt(double time_s) const {
    const core::Skeleton& skeleton = subject_.skeleton;
    core::Pose pose = core::Pose::Reference(skeleton);
    const double phase_left = Fraction(time_s / stride_s_);
    const double two_pi = 2.0 * std::numbers::pi;
    const double rotation = PelvisRotation(phase_left);
    const double obliquity = PelvisObliquity(phase_left);

    const core::Rigid3 world_from_hips = PelvisAt(time_s);
    pose.local_rotations[body_.hips] = world_from_hips.rotation;
    pose.local_translations[body_.hips] = world_from_hips.translation;
    for (int side = 0; side < 2; ++side) PlaceFoot(side, time_s, world_from_hips, pose);

    // Trunk upright over the tilting pelvis, counter-rotating; head level.
    SetBallAngles(skeleton, body_.lower_back, {style_.trunk_lean_rad, -obliquity, -0.4 * rotation}, pose);
    SetBallAngles(skeleton, body_.spine, {0.0, 0.0, -0.4 * rotation}, pose);
    SetBallAngles(skeleton, body_.spine1, {0.0, 0.0, -0.4 * rotation}, pose);
    SetBallAngles(skeleton, body_.neck, {-0.5 * style_.trunk_lean_rad, 0.0, 0.2 * rotation}, pose);
    SetBallAngles(skeleton, body_.head, {-0.5 * style_.trunk_lean_rad, 0.0, 0.0}, pose);

    // Arms swing against the legs: each arm is back when its own leg is forward.
    for (int side = 0; side < 2; ++side) {
      const double phase = phase_left - 0.5 * side;
      const double swing = std::cos(two_pi * phase);
      const Side which = static_cast<Side>(side);
      const ArmJoints& arm = body_.arms[side];
      SetBallAngles(skeleton, arm.shoulder, which,
                    {0.0, style_.arm_elevation_rad, style_.arm_bias_rad + style_.arm_swing_rad * swing}, pose);
      SetJointAngles(skeleton, arm.elbow, style_.elbow_rad + style_.elbow_swing_rad * 0.5 * (1.0 - swing), 0.0,
                     pose);
    }
    return pose;
  }

 private:
  // Footprint k of a side: the k-th heel strike of that foot (the left
  // strikes at k · stride, the right half a stride later).
  Footprint FootprintOf(int side, double k) const {
    const double strike_time = (k + 0.5 * side) * stride_s_;
    const double heel_arc = speed_ * strike_time + style_.strike_ahead_steps * step_m_;
    const double ankle_arc = heel_arc + feet_[side].heel_in_foot.y();
    const double offset = scale_ * style_.foot_offset_m * (side == 0 ? 1.0 : -1.0);
    const double yaw_arc = speed_ * (strike_time + 0.5 * style_.stance * stride_s_);
    return {path_.At(ankle_arc, offset), path_.Yaw(yaw_arc)};
  }

  double StancePitch(double phase) const {
    if (phase < style_.heel_rocker_end) {
      return style_.strike_pitch_rad * (1.0 - Smoothstep(phase / style_.heel_rocker_end));
    }
    if (phase < style_.heel_off) return 0.0;
    return style_.toe_off_pitch_rad * Smoothstep((phase - style_.heel_off) / (style_.stance - style_.heel_off));
  }

  double PelvisRotation(double phase_left) const {
    return -style_.pelvis_rotation_rad * std::cos(2.0 * std::numbers::pi * phase_left);
  }
  // Towards the stance side: +1 at the left foot's mid-stance.
  double TowardsLeft(double phase_left) const { return std::cos(2.0 * std::numbers::pi * (phase_left - 0.5 * style_.stance)); }
  double PelvisObliquity(double phase_left) const { return -style_.pelvis_obliquity_rad * TowardsLeft(phase_left); }

  // The pelvis (the root's world frame) at a time.
  core::Rigid3 PelvisAt(double time_s) const {
    const double phase_left = Fraction(time_s / stride_s_);
    const double s = speed_ * time_s;
    const double bob = scale_ * style_.bob_m * std::cos(4.0 * std::numbers::pi * (phase_left - 0.5 * style_.stance));
    const double height = subject_.skeleton.joint(body_.hips).offset_in_parent.z() - scale_ * style_.pelvis_drop_m +
                          (style_.lowest_at_mid_stance ? -bob : bob);
    const Eigen::Vector2d xy = path_.At(s, scale_ * style_.sway_m * TowardsLeft(phase_left));
    core::Rigid3 world_from_hips;
    world_from_hips.rotation =
        Eigen::AngleAxisd(path_.Yaw(s) + PelvisRotation(phase_left), Eigen::Vector3d::UnitZ()) *
        Eigen::AngleAxisd(PelvisObliquity(phase_left), Eigen::Vector3d::UnitY());
    // Lowered, smoothly, where a leg could not otherwise reach its foot.
    double z = height;
    for (int side = 0; side < 2; ++side) {
      const Eigen::Vector3d hip = world_from_hips.rotation * subject_.skeleton.joint(body_.legs[side].hip).offset_in_parent;
      const Eigen::Vector3d ankle = AnkleTarget(side, time_s);
      const double horizontal = (ankle.head<2>() - xy - hip.head<2>()).norm();
      const double reach = kReachFraction * leg_length_m_;
      const double highest = ankle.z() + std::sqrt(std::max(reach * reach - horizontal * horizontal, 0.0)) - hip.z();
      z = SmoothMin(z, highest, scale_ * kSmoothMinWidthM);
    }
    world_from_hips.translation = {xy.x(), xy.y(), z};
    return world_from_hips;
  }

  // Where a foot's ankle joint is at a time: on its footprint in stance,
  // between two footprints in swing.
  Eigen::Vector3d AnkleTarget(int side, double time_s) const {
    const double cycles = time_s / stride_s_ - 0.5 * side;
    const double k = std::floor(cycles);
    const double phase = cycles - k;
    const Footprint here = FootprintOf(side, k);
    if (phase < style_.stance) {
      return FootOnFloor(feet_[side], here.ankle_xy, here.yaw_rad, StancePitch(phase)).ankle_in_world;
    }
    const Footprint next = FootprintOf(side, k + 1.0);
    return SwingAnkle(side, here, next, (phase - style_.stance) / (1.0 - style_.stance));
  }

  // The ankle in swing, u from 0 (toe-off) to 1 (heel strike): moving
  // between its two stance positions, lifted in between.
  Eigen::Vector3d SwingAnkle(int side, const Footprint& here, const Footprint& next, double u) const {
    const FootGeometry& foot = feet_[side];
    const Eigen::Vector3d lift = FootOnFloor(foot, here.ankle_xy, here.yaw_rad, style_.toe_off_pitch_rad).ankle_in_world;
    const Eigen::Vector3d land = FootOnFloor(foot, next.ankle_xy, next.yaw_rad, style_.strike_pitch_rad).ankle_in_world;
    Eigen::Vector3d ankle = lift + Smoothstep(u) * (land - lift);
    ankle.z() += scale_ * style_.clearance_m * std::sin(std::numbers::pi * u);
    return ankle;
  }

  // The ankle's angles with the foot placed so, the pelvis at `world_from_hips`.
  Eigen::Vector2d AnkleAngles(int side, const FootPlacement& foot, const core::Rigid3& world_from_hips) const {
    core::Pose scratch = core::Pose::Reference(subject_.skeleton);
    const LegJoints& leg = body_.legs[side];
    PlaceLeg(subject_, leg, world_from_hips, foot, scratch);
    return JointAnglesFromRotation(subject_.skeleton.joint(leg.ankle), scratch.local_rotations[leg.ankle]).head<2>();
  }

  void PlaceFoot(int side, double time_s, const core::Rigid3& world_from_hips, core::Pose& pose) const {
    const double cycles = time_s / stride_s_ - 0.5 * side;
    const double k = std::floor(cycles);
    const double phase = cycles - k;
    const FootGeometry& foot = feet_[side];
    const LegJoints& leg = body_.legs[side];
    const Footprint here = FootprintOf(side, k);
    if (phase < style_.stance) {
      PlaceLeg(subject_, leg, world_from_hips, FootOnFloor(foot, here.ankle_xy, here.yaw_rad, StancePitch(phase)),
               pose);
      return;
    }

    // Swing, from toe-off on this footprint to heel strike on the next: the
    // ankle moves between the two, lifted in between; the ankle angle goes
    // from its toe-off value through a slight dorsiflexion to its heel-strike
    // value, so the toes clear the floor.
    const Footprint next = FootprintOf(side, k + 1.0);
    const FootPlacement lift = FootOnFloor(foot, here.ankle_xy, here.yaw_rad, style_.toe_off_pitch_rad);
    const FootPlacement land = FootOnFloor(foot, next.ankle_xy, next.yaw_rad, style_.strike_pitch_rad);
    const double lift_time = (k + 0.5 * side + style_.stance) * stride_s_;
    const double land_time = (k + 1.0 + 0.5 * side) * stride_s_;
    const Eigen::Vector2d lift_angles = AnkleAngles(side, lift, PelvisAt(lift_time));
    const Eigen::Vector2d land_angles = AnkleAngles(side, land, PelvisAt(land_time));
    const Eigen::Vector2d mid_angles(style_.swing_ankle_rad, 0.0);

    const double u = (phase - style_.stance) / (1.0 - style_.stance);
    const double w = Smoothstep(u);
    const Eigen::Vector2d ankle_angles = u < kMidSwing
                                             ? lift_angles + Smoothstep(u / kMidSwing) * (mid_angles - lift_angles)
                                             : mid_angles + Smoothstep((u - kMidSwing) / (1.0 - kMidSwing)) *
                                                                (land_angles - mid_angles);
    const Eigen::Vector3d ankle = SwingAnkle(side, here, next, u);
    // The knee bends square to a foot pitched between its toe-off and
    // heel-strike pitches, as at both ends of the swing.
    const double reference_pitch = Lerp(style_.toe_off_pitch_rad, style_.strike_pitch_rad, w);
    const Eigen::Vector3d back = Eigen::AngleAxisd(Lerp(here.yaw_rad, next.yaw_rad, w), Eigen::Vector3d::UnitZ()) *
                                 (Eigen::AngleAxisd(reference_pitch, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitY());
    PlaceLegWithAnkleAngles(subject_, leg, world_from_hips, ankle, back, ankle_angles, 0.0, pose);
    // The toes stay level while the heel is up (as at toe-off) and relax to
    // neutral as the foot comes level.
    const Eigen::Quaterniond world_from_foot = world_from_hips.rotation * pose.local_rotations[leg.hip] *
                                               pose.local_rotations[leg.knee] * pose.local_rotations[leg.ankle];
    const double foot_pitch = std::asin(std::clamp((world_from_foot * Eigen::Vector3d::UnitY()).z(), -1.0, 1.0));
    const double toe_angle = -std::clamp(foot_pitch, 0.0, style_.toe_off_pitch_rad);
    pose.local_rotations[leg.toe] =
        RotationFromJointAngles(subject_.skeleton.joint(leg.toe), Eigen::Vector3d(toe_angle, 0.0, 0.0));
  }

  const Subject& subject_;
  BodyJoints body_;
  GaitStyle style_;
  CirclePath path_;
  double speed_;
  double scale_;
  double step_m_ = 0.0;
  double stride_s_ = 0.0;
  double leg_length_m_ = 0.0;  // hip to ankle, straight
  FootGeometry feet_[2];
};

}  // namespace

core::Pose GaitPoseAt(const Subject& subject, const GaitSettings& settings, double time_s) {
  return GaitModel(subject, settings).PoseAt(time_s);
}

}  // namespace opticap::synthetic
