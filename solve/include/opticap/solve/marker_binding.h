#pragma once
// Which trajectory of a take is which marker of a model: labels matched by
// name, ignoring a "<subject>:" prefix on either side
// (core::MarkerSet::FindIgnoringSubjectPrefix).

#include <string>
#include <vector>

#include "opticap/core/trajectories.h"
#include "opticap/solve/frame_markers.h"
#include "opticap/solve/skeleton_model.h"

namespace opticap::solve {

struct MarkerBinding {
  std::vector<int> trajectory_of_marker;     // per model marker: the take's trajectory, -1 when absent
  std::vector<std::string> missing_markers;  // model markers the take has no trajectory for
  std::vector<std::string> unused_labels;    // take trajectories no model marker takes (a second
                                             // trajectory of one marker among them)
  int BoundCount() const;
};

// Throws core::Error when no trajectory of the take matches a marker of the
// model (an unlabelled take, or a template of another marker set), naming a
// few of the take's labels and the model's.
MarkerBinding BindMarkers(const SkeletonModel& model, const core::MarkerTrajectories& take);

// One frame of the take in the model's marker order. Throws core::Error
// naming the marker and the frame (as the take numbers it) when a sample
// present in the take has a position that is not finite.
void FrameMarkersOf(const core::MarkerTrajectories& take, const MarkerBinding& binding, int frame,
                    FrameMarkers& markers);

// The take's trajectories grouped by the joint the model attaches their
// markers to: the markers of one segment, which move rigidly together (the
// rigid groups of triangulate::FillGaps). Joints with fewer than two bound
// markers give no group.
std::vector<std::vector<int>> TrajectoriesBySegment(const SkeletonModel& model, const MarkerBinding& binding);

}  // namespace opticap::solve
