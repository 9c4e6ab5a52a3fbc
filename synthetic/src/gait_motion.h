#pragma once
// Walking and jogging along a circle around the volume centre.

#include "opticap/core/motion.h"
#include "opticap/synthetic/subject.h"

namespace opticap::synthetic {

enum class Gait { kWalk, kJog };

struct GaitSettings {
  Gait gait = Gait::kWalk;
  double speed_m_per_s = 1.3;
  double path_radius_m = 1.2;
};

// The pose at time_s. Step length grows with height and with the square
// root of speed; the cadence follows from them.
core::Pose GaitPoseAt(const Subject& subject, const GaitSettings& settings, double time_s);

}  // namespace opticap::synthetic
