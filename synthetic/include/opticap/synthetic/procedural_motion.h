#pragma once
// Procedural motions of a CMU-like subject (subject.h), evaluated at any
// time, so a motion can be sampled at any rate.
//
//   kTPose          the reference pose, still, at the origin, soles on the floor
//   kRangeOfMotion  from the T-pose, each joint group in turn through 90 %
//                   of each end of its limits and back: head and neck
//                   (flexion, lateral bend, rotation), clavicles, shoulders
//                   (elevation, horizontal flexion, rotation), elbows,
//                   wrists, trunk, then per leg hip flexion with the knee,
//                   hip extension, abduction, adduction, rotation, ankle
//                   and toes; standing at the origin. The sequence spans
//                   the frames, from the first to the last (about 30 s of
//                   them keep hands below 7 m/s; at 10 s they reach 20 m/s).
//   kWalk, kJog     anticlockwise (seen from above) along a circle of
//                   path_radius_m around x = y = 0, starting at
//                   (path_radius_m, 0) heading +y, facing along the path.
//                   Feet are placed on footprints beside the path and the
//                   legs reach them by inverse kinematics, so a foot does
//                   not slide while it is flat on the floor: heel strike,
//                   roll onto the sole, heel-off about the ball of the foot,
//                   toe-off, swing. Pelvis bob, sway, rotation and
//                   obliquity, arms swinging against the legs. Walking has
//                   double support; jogging a flight phase.
//   kJump           countermovement jumps in place at the origin, one every
//                   2 s: crouch, push off, flight with the feet about 0.3 m
//                   up, landing, standing.
// Joint angles stay within the subject's limits; hinge and universal joints
// move only about their axes.

#include <optional>
#include <string_view>

#include "opticap/core/motion.h"
#include "opticap/synthetic/subject.h"

namespace opticap::synthetic {

enum class MotionKind { kTPose, kRangeOfMotion, kWalk, kJog, kJump };

std::string_view ToString(MotionKind kind);  // "tpose", "rom", "walk", "jog", "jump"
// The names ToString gives, any case; std::nullopt for anything else.
std::optional<MotionKind> ParseMotionKind(std::string_view name);

inline constexpr double kDefaultWalkSpeedMPerS = 1.3;
inline constexpr double kDefaultJogSpeedMPerS = 2.2;
// Walk and jog: the largest speed² / path radius. A tighter turn would need
// a lean into it that these motions do not make.
inline constexpr double kMaxTurnAccelerationMPerS2 = 5.0;

struct ProceduralMotionOptions {
  MotionKind kind = MotionKind::kWalk;
  int frame_count = 240;   // at least 1
  double rate_hz = 120.0;  // (0, 10000]
  // Walk and jog: the circle's radius, 0.5 to 10 m. The default keeps the
  // subject inside the default capture volume (capture_volume.h).
  double path_radius_m = 1.2;
  // Walk and jog: speed along the path; unset means the kind's default
  // (kDefaultWalkSpeedMPerS, kDefaultJogSpeedMPerS). Walking takes 0.5 to
  // 1.8 m/s, jogging 1.6 to 3.5 m/s, and speed² / path_radius_m must not
  // exceed kMaxTurnAccelerationMPerS2 (a 1.2 m circle allows 2.45 m/s).
  // Other kinds ignore it.
  std::optional<double> speed_m_per_s;

  void Check() const;  // throws core::Error
};

// The speed a walk or jog with these options moves at (0 for other kinds).
double ProceduralSpeed(const ProceduralMotionOptions& options);

// frame_count poses, frame f at time f / rate_hz. Throws core::Error for
// invalid options or a subject without the CMU joint names.
core::Motion MakeProceduralMotion(const Subject& subject, const ProceduralMotionOptions& options);

// The same motion at any time (seconds); frame_count matters only to
// kRangeOfMotion, whose sequence it spreads over (frame_count − 1) / rate_hz.
core::Pose ProceduralPoseAt(const Subject& subject, const ProceduralMotionOptions& options, double time_s);

}  // namespace opticap::synthetic
