#include "range_of_motion.h"

#include <algorithm>
#include <functional>
#include <numbers>
#include <vector>

#include "body_joints.h"
#include "motion_curves.h"
#include "opticap/core/euler.h"

namespace opticap::synthetic {
namespace {


// kRangeOfMotionReach of a left-side (or centre) joint's lower or upper
// limit about one of its axes (ball joints: 0 = x, 1 = y, 2 = z) or of one
// component (hinge, universal).
double Reach(const core::Joint& joint, int axis, bool upper) {
  int component = axis;
  if (joint.type == core::JointType::kBall) {
    for (int i = 0; i < 3; ++i) {
      if (core::EulerAxis(joint.limits.order, i) == axis) component = i;
    }
  }
  return kRangeOfMotionReach * (upper ? joint.limits.max_rad[component] : joint.limits.min_rad[component]);
}

// Over u in [0, 1]: eases in over the first fifth, holds, eases out over
// the last fifth.
double Envelope(double u) { return Smoothstep(u / 0.2) * (1.0 - Smoothstep((u - 0.8) / 0.2)); }
// u's middle three fifths as [0, 1].
double Middle(double u) { return std::clamp((u - 0.2) / 0.6, 0.0, 1.0); }

// From 0 through the upper and the lower reach of a joint about one axis and back.
double Through(const core::Joint& joint, int axis, double u) {
  return SwingThrough(u, Reach(joint, axis, true), Reach(joint, axis, false));
}

Eigen::Vector3d AxisVector(int axis, double angle) {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  xyz[axis] = angle;
  return xyz;
}

struct Part {
  double weight;
  std::function<void(double u, core::Pose& pose)> apply;
};

// The parts refer to `skeleton` and `body`, which must outlive them.
std::vector<Part> Parts(const core::Skeleton& skeleton, const BodyJoints& body) {
  std::vector<Part> parts;
  const auto joint = [&](int index) -> const core::Joint& { return skeleton.joint(index); };

  // Head and neck, then the trunk: each axis in turn, all joints together.
  const auto chain_part = [&](std::vector<int> chain, int axis) {
    parts.push_back({1.0, [&skeleton, chain, axis](double u, core::Pose& pose) {
                       for (int index : chain) {
                         SetBallAngles(skeleton, index, AxisVector(axis, Through(skeleton.joint(index), axis, u)), pose);
                       }
                     }});
  };
  for (int axis = 0; axis < 3; ++axis) chain_part({body.neck, body.neck1, body.head}, axis);

  // Both arms together: clavicles (elevation, protraction), shoulders
  // (elevation, horizontal flexion, axial rotation), elbows, wrists.
  const auto arms_part = [&](double weight, std::function<void(const ArmJoints&, Side, double, core::Pose&)> move) {
    parts.push_back({weight, [&body, move](double u, core::Pose& pose) {
                       for (int side = 0; side < 2; ++side) move(body.arms[side], static_cast<Side>(side), u, pose);
                     }});
  };
  const core::Joint& clavicle = joint(body.arms[0].clavicle);
  const core::Joint& shoulder = joint(body.arms[0].shoulder);
  const core::Joint& elbow = joint(body.arms[0].elbow);
  const core::Joint& wrist = joint(body.arms[0].wrist);
  for (int axis : {1, 2}) {
    arms_part(1.0, [&skeleton, &clavicle, axis](const ArmJoints& arm, Side side, double u, core::Pose& pose) {
      SetBallAngles(skeleton, arm.clavicle, side, AxisVector(axis, Through(clavicle, axis, u)), pose);
    });
  }
  for (int axis : {1, 2, 0}) {
    arms_part(axis == 1 ? 2.0 : 1.5,
              [&skeleton, &shoulder, axis](const ArmJoints& arm, Side side, double u, core::Pose& pose) {
                SetBallAngles(skeleton, arm.shoulder, side, AxisVector(axis, Through(shoulder, axis, u)), pose);
              });
  }
  arms_part(1.0, [&skeleton, &elbow](const ArmJoints& arm, Side, double u, core::Pose& pose) {
    SetJointAngles(skeleton, arm.elbow, GoAndReturn(u, Reach(elbow, 0, true)), 0.0, pose);
  });
  for (int component : {0, 1}) {
    arms_part(1.0, [&skeleton, &wrist, component](const ArmJoints& arm, Side, double u, core::Pose& pose) {
      const double angle = Through(wrist, component, u);
      SetJointAngles(skeleton, arm.wrist, component == 0 ? angle : 0.0, component == 1 ? angle : 0.0, pose);
    });
  }

  for (int axis = 0; axis < 3; ++axis) chain_part({body.lower_back, body.spine, body.spine1}, axis);

  // Each leg in turn, standing on the other one.
  for (int side = 0; side < 2; ++side) {
    const Side which = static_cast<Side>(side);
    const LegJoints& leg = body.legs[side];
    const LegJoints& left_leg = body.legs[0];
    const double hip_flexion = Reach(joint(left_leg.hip), 0, false);
    const double hip_extension = Reach(joint(left_leg.hip), 0, true);
    const double knee_flexion = Reach(joint(left_leg.knee), 0, true);
    // The foot kept level as far as the ankle allows (hip flexion and knee
    // angles pitch the shank about x, hip ab- and adduction roll it about y),
    // so that a foot leaving the floor lifts off it rather than digging in.
    const core::Joint& ankle = joint(left_leg.ankle);
    const auto level_foot = [&skeleton, leg, &ankle](double shank_pitch, double shank_roll, core::Pose& pose) {
      SetJointAngles(skeleton, leg.ankle, std::clamp(-shank_pitch, Reach(ankle, 0, false), Reach(ankle, 0, true)),
                     std::clamp(-shank_roll, Reach(ankle, 1, false), Reach(ankle, 1, true)), pose);
    };
    // Knee up: hip and knee flex together.
    parts.push_back({1.5, [&skeleton, leg, which, hip_flexion, knee_flexion, level_foot](double u, core::Pose& pose) {
                       const double hip = GoAndReturn(u, hip_flexion);
                       const double knee = GoAndReturn(u, knee_flexion);
                       SetBallAngles(skeleton, leg.hip, which, {hip, 0.0, 0.0}, pose);
                       SetJointAngles(skeleton, leg.knee, knee, 0.0, pose);
                       level_foot(hip + knee, 0.0, pose);
                     }});
    // Heel kicked back: the knee bends, then the hip extends.
    parts.push_back({1.0, [&skeleton, leg, which, hip_extension, level_foot](double u, core::Pose& pose) {
                       const double hip = hip_extension * GoAndReturn(Middle(u), 1.0);
                       const double knee = 90 * kDeg * Envelope(u);
                       SetBallAngles(skeleton, leg.hip, which, {hip, 0.0, 0.0}, pose);
                       SetJointAngles(skeleton, leg.knee, knee, 0.0, pose);
                       level_foot(hip + knee, 0.0, pose);
                     }});
    // Abduction with a straight leg; adduction passing in front of the other leg.
    const double abduction = Reach(joint(left_leg.hip), 1, false);
    const double adduction = Reach(joint(left_leg.hip), 1, true);
    parts.push_back({1.0, [&skeleton, leg, which, abduction, level_foot](double u, core::Pose& pose) {
                       const double roll = GoAndReturn(u, abduction);
                       SetBallAngles(skeleton, leg.hip, which, {0.0, roll, 0.0}, pose);
                       level_foot(0.0, roll, pose);
                     }});
    parts.push_back({1.0, [&skeleton, leg, which, adduction, level_foot](double u, core::Pose& pose) {
                       const double pitch = GoAndReturn(u, -35 * kDeg);
                       const double roll = GoAndReturn(u, adduction);
                       SetBallAngles(skeleton, leg.hip, which, {pitch, roll, 0.0}, pose);
                       level_foot(pitch, roll, pose);
                     }});
    // Axial rotation with hip and knee at 90°.
    const double rotation_in = Reach(joint(left_leg.hip), 2, false);
    const double rotation_out = Reach(joint(left_leg.hip), 2, true);
    parts.push_back({1.5, [&skeleton, leg, which, rotation_in, rotation_out](double u, core::Pose& pose) {
                       const double e = Envelope(u);
                       const double twist = SwingThrough(Middle(u), rotation_out, rotation_in);
                       SetBallAngles(skeleton, leg.hip, which, {-90 * kDeg * e, 0.0, twist}, pose);
                       SetJointAngles(skeleton, leg.knee, 90 * kDeg * e, 0.0, pose);
                     }});
    // Ankle and toes with the foot lifted in front.
    for (int component : {0, 1}) {
      parts.push_back({1.0, [&skeleton, leg, which, component, left_leg](double u, core::Pose& pose) {
                         const double e = Envelope(u);
                         SetBallAngles(skeleton, leg.hip, which, {-60 * kDeg * e, 0.0, 0.0}, pose);
                         SetJointAngles(skeleton, leg.knee, 60 * kDeg * e, 0.0, pose);
                         const double angle = Through(skeleton.joint(left_leg.ankle), component, Middle(u));
                         SetJointAngles(skeleton, leg.ankle, component == 0 ? angle : 0.0,
                                        component == 1 ? angle : 0.0, pose);
                         if (component == 0) {
                           SetJointAngles(skeleton, leg.toe, Through(skeleton.joint(left_leg.toe), 0, Middle(u)), 0.0,
                                          pose);
                         }
                       }});
    }
  }
  return parts;
}

}  // namespace

core::Pose RangeOfMotionPoseAt(const Subject& subject, double duration_s, double time_s) {
  const core::Skeleton& skeleton = subject.skeleton;
  const BodyJoints body = FindBodyJoints(skeleton);
  const std::vector<Part> parts = Parts(skeleton, body);
  double total_weight = 0.0;
  for (const Part& part : parts) total_weight += part.weight;

  core::Pose pose = core::Pose::Reference(skeleton);
  const double progress = std::clamp(time_s / duration_s, 0.0, 1.0) * total_weight;
  double start = 0.0;
  for (const Part& part : parts) {
    if (progress < start + part.weight || &part == &parts.back()) {
      part.apply(std::clamp((progress - start) / part.weight, 0.0, 1.0), pose);
      break;
    }
    start += part.weight;
  }
  return pose;
}

}  // namespace opticap::synthetic
