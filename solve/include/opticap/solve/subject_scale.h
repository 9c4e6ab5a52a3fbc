#pragma once
// The overall size of a subject against a body template, from a take: the
// first step of subject calibration (subject_calibration.h), and enough on
// its own to solve a take with a built-in template of the wrong height.

#include "opticap/core/body_template.h"
#include "opticap/core/trajectories.h"
#include "opticap/solve/frame_range.h"
#include "opticap/solve/marker_binding.h"

namespace opticap::solve {

// The median, over pairs of seen markers on one joint (at least 3 cm apart
// in the template) in up to 200 frames of `ranges` (evenly strided), of
// their distance in the take over their distance in the template. 1 when no
// such pair is seen. Throws core::Error when there is no range or one is
// empty or outside the take (FramesOfRanges).
double EstimateSubjectScale(const core::BodyTemplate& body, const core::MarkerTrajectories& take,
                            const MarkerBinding& binding, const std::vector<FrameRange>& ranges);

// The template with every length multiplied by `scale` (joint offsets,
// marker offsets, capsules, height); the marker radius stays. Throws
// core::Error unless scale is finite and positive.
core::BodyTemplate ScaledBodyTemplate(const core::BodyTemplate& body, double scale);

}  // namespace opticap::solve
