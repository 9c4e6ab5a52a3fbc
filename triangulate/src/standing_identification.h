#pragma once
// Identification from the frames where the subject stands: the standing
// pose is fitted (pose_identification.h) at frames spread over the take,
// each fit votes for a label per track present, and a track takes the label
// most of its fits gave it. A wrong fit at one frame (a foot marker taken
// for its neighbour) is outvoted by the others. The frames are tried coarse
// to fine, and a frame is not fitted once every unlabelled track in it is
// decided.

#include "labelling_workspace.h"
#include "opticap/triangulate/label_tracks.h"
#include "opticap/triangulate/labelling_template.h"

namespace opticap::triangulate {

// Labels unlabelled tracks; returns how many.
int IdentifyFromStandingPoses(const LabellingTemplate& labelling_template, const LabellingOptions& options,
                              LabellingWorkspace& workspace);

}  // namespace opticap::triangulate
