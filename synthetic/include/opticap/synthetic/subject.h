#pragma once
// The synthetic subject: the built-in "cmu41" body template of core — a
// CMU-like skeleton, the CMU 41-marker set on it and a body of capsules that
// hides markers from cameras. Its frames, joints, limits and markers are
// described with the definition, in core/cmu41_template.h; these names are
// the synthetic capture's words for the same things.

#include "opticap/core/body_template.h"
#include "opticap/core/cmu41_template.h"

namespace opticap::synthetic {

using BodyCapsule = core::BodyCapsule;
using Subject = core::BodyTemplate;
using SubjectOptions = core::BodyTemplateOptions;  // height 1.0 to 2.3 m, marker radius 0.002 to 0.02 m
using core::kCmu41MarkerLabels;

// core::MakeCmu41Template: the CMU-like subject with the 41-marker set.
inline Subject MakeCmu41Subject(const SubjectOptions& options = {}) { return core::MakeCmu41Template(options); }

}  // namespace opticap::synthetic
