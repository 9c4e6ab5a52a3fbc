#pragma once
// A cold start for inverse kinematics, from the seen markers alone: the root
// placed by a rigid fit of its own markers (or, with fewer than three of
// them seen, of every seen marker in the reference pose), then joint by
// joint down the tree, each turned by a rigid fit about its origin of its
// own seen markers (of its children's, in the reference pose, for a joint
// without markers of its own), projected onto what the joint frees. A joint
// with fewer than two such markers seen stays in its reference rotation.

#include <vector>

#include "opticap/solve/frame_markers.h"
#include "opticap/solve/skeleton_model.h"

namespace opticap::solve {

// Throws core::Error when the markers' sizes do not match the model.
std::vector<double> InitialParameters(const SkeletonModel& model, const FrameMarkers& markers);

}  // namespace opticap::solve
