#pragma once
// The reference that ReconstructFrame is measured against (tests and
// bench/triangulation_bench.cc): every camera pair, every blob pair, a DLT
// point, support counted in every other camera by looking at all its blobs;
// no epipolar gating, no grid, no predictions. Candidates are taken most rays
// first, then lowest cost, each blob serving one point (a merged blob two),
// and every accepted point gets the same Gauss-Newton refinement as in
// ReconstructFrame, so on clean data both give the same points.

#include <span>

#include "opticap/core/observation.h"
#include "opticap/triangulate/frame_points.h"
#include "opticap/triangulate/prepared_rig.h"
#include "opticap/triangulate/triangulation_options.h"

namespace opticap::triangulate {

// Same inputs, gates, errors and output as ReconstructFrame without predictions.
FramePoints BruteForceReconstructFrame(const PreparedRig& rig, std::span<const core::CameraFrame> frames,
                                       const TriangulationOptions& options);

}  // namespace opticap::triangulate
