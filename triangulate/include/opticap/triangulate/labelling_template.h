#pragma once
// What labelling knows of a marker set before it sees a take: the marker
// names, the rigid segment each marker rides on, where every marker and
// joint sits in the reference pose (the T-pose, world Z up) and how the
// segments hang together. Made from a skeleton and a marker set; the
// labeller (label_tracks.h) matches unlabelled tracks against it.

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "opticap/core/marker_set.h"
#include "opticap/core/skeleton.h"

namespace opticap::triangulate {

// A rigid part of the body: one movable joint of the skeleton with every
// fixed joint below it merged in (a fixed joint cannot move against its
// parent, so its markers ride on the parent's segment).
struct LabellingSegment {
  std::string name;   // the skeleton joint's name
  int joint = -1;     // index into the skeleton
  int parent = -1;    // index into LabellingTemplate::segments; -1 for a root
  std::vector<int> children;  // segments whose parent this is
  std::vector<int> markers;   // indices into LabellingTemplate::names
  // The joint's position in the reference pose: the point this segment
  // turns about against its parent, fixed in both.
  Eigen::Vector3d origin_in_world = Eigen::Vector3d::Zero();
  // The largest angle (radians) the segment turns from the reference pose
  // against its parent, from the joint's limits (the sum of its Euler
  // ranges' extremes); π for a joint without limits or a root.
  double max_turn_rad = 3.141592653589793;
};

struct LabellingTemplate {
  std::vector<std::string> names;  // marker names, without any "subject:" prefix
  std::vector<int> segment_of_marker;                 // index into segments, per marker
  std::vector<Eigen::Vector3d> reference_in_world;   // per marker, reference pose (metres)
  std::vector<LabellingSegment> segments;             // parents before children

  int MarkerCount() const { return static_cast<int>(names.size()); }
  int SegmentCount() const { return static_cast<int>(segments.size()); }
  // The marker called `name`, ignoring a "subject:" prefix on either side
  // ("Male:LFHD" finds "LFHD"); -1 when absent.
  int Find(std::string_view name) const;
};

// Segments from the skeleton's movable joints, reference positions by
// forward kinematics of the reference pose. Throws core::Error when the
// marker set does not fit the skeleton, is empty, or names a marker twice
// once prefixes are dropped.
LabellingTemplate MakeLabellingTemplate(const core::Skeleton& skeleton, const core::MarkerSet& marker_set);

}  // namespace opticap::triangulate
