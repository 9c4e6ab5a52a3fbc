#pragma once
// Growth of the labelling over a whole take: each unlabelled track is given
// the free label whose learned distances to the labels present with it and
// whose continuity with that label's previous and next tracks fit it best,
// when that is clear; longest tracks first, until nothing changes.

#include "label_pair_model.h"
#include "labelling_workspace.h"
#include "opticap/triangulate/label_tracks.h"

namespace opticap::triangulate {

// Mean squared normalised residual of track t as `marker`: its distances to
// the marker's partners (model) at up to a couple of dozen of its frames,
// and its continuity with the marker's tracks just before and after it.
// Infinity when nothing measures it.
double LabelFitCost(const LabellingWorkspace& workspace, const LabelPairModel& model,
                    const LabellingOptions& options, int t, int marker);

// Returns how many tracks it labelled.
int GrowLabels(const LabelPairModel& model, const LabellingOptions& options, LabellingWorkspace& workspace);

}  // namespace opticap::triangulate
