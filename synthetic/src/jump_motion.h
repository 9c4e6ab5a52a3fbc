#pragma once
// A countermovement jump in place at the volume centre, repeated every
// kJumpCycleS: stand, crouch with the arms swinging back, push off with the
// arms swinging forward, fly (feet about 0.3 m up), land and absorb, stand.

#include "opticap/core/motion.h"
#include "opticap/synthetic/subject.h"

namespace opticap::synthetic {

inline constexpr double kJumpCycleS = 2.0;
inline constexpr double kJumpFlightHeightM = 0.3;

core::Pose JumpPoseAt(const Subject& subject, double time_s);

}  // namespace opticap::synthetic
