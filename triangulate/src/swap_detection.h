#pragma once
// Swap detection: a labelled track whose distances to its segment-mates
// (the other markers of its rigid segment; for a marker alone on its
// segment, the labels whose distance to it varies least) break rigidity for
// a run of frames is cut at the run's ends, and the part that no longer
// fits loses its label, to be labelled again.

#include <cstdint>
#include <vector>

#include "label_pair_model.h"
#include "labelling_workspace.h"
#include "opticap/triangulate/label_tracks.h"
#include "opticap/triangulate/labelling_template.h"

namespace opticap::triangulate {

struct TrackCut {
  int source = -1;         // input track
  std::int64_t frame = 0;  // first frame of the later part
};

// The cuts made (new workspace tracks hold the later parts).
std::vector<TrackCut> SplitSwappedTracks(const LabellingTemplate& labelling_template, const LabelPairModel& model,
                                         const LabellingOptions& options, LabellingWorkspace& workspace);

}  // namespace opticap::triangulate
