#pragma once
// A range-of-motion sequence, like the one a motion-capture session starts
// with: from the T-pose, one joint group after another moves through most of
// its limits and back (head, clavicles, shoulders, elbows, wrists, trunk,
// then each leg's hip, knee, ankle and toes), the subject standing at the
// volume centre. The sequence is spread over `duration_s`; each part starts
// and ends in the T-pose at rest, so the whole is smooth.

#include "opticap/core/motion.h"
#include "opticap/synthetic/subject.h"

namespace opticap::synthetic {

// Each joint reaches this fraction of each end of its limits.
inline constexpr double kRangeOfMotionReach = 0.9;

core::Pose RangeOfMotionPoseAt(const Subject& subject, double duration_s, double time_s);

}  // namespace opticap::synthetic
