#pragma once
// The calibration scene's capture (internal to synthetic): board views, a
// wand wave and an L-frame, each in a folder of its own, seen by the rig the
// subject scenes of the same seed use.

#include "opticap/synthetic/capture.h"

namespace opticap::synthetic::internal {

CaptureReport SynthesizeCalibrationCapture(const Scene& scene, const CaptureOptions& options, int threads);

}  // namespace opticap::synthetic::internal
