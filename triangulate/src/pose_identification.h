#pragma once
// Identification from a standing pose, in one frame: the template's
// reference pose, scaled to the subject's height, is stood on the floor and
// turned about the vertical until its trunk and legs fit the points; then,
// down the segment tree, each segment turns about its joint (where its
// parent puts it) to take the points that fit it best. Works for the poses a
// take usually starts in (a T-pose, arms down, anything between) whatever the
// marker placement's differences from the template, which distance-only
// identification cannot tell from a wrong label.

#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "opticap/triangulate/labelling_template.h"

namespace opticap::triangulate {

struct PoseIdentification {
  std::vector<int> point_of_marker;  // per template marker, index into the points, or -1
  int assigned = 0;                  // markers given a point
  double scale = 1.0;                // subject / template
  double rms_m = 0.0;                // RMS distance of the assigned points from the fitted pose's markers
};

// The points of one frame (a marker's position each, ghosts among them) in
// the world frame, Z up. `spread_m`, when given, holds for each pair of
// points the standard deviation of their distance over the frames around
// (negative when unknown): markers of one segment must keep theirs. nullopt when the points do not look like the
// template standing (too few assigned markers, or a fit worse than a few
// centimetres).
std::optional<PoseIdentification> IdentifyStandingPose(const LabellingTemplate& labelling_template,
                                                       std::span<const Eigen::Vector3d> points_in_world,
                                                       const Eigen::MatrixXd* spread_m = nullptr);

}  // namespace opticap::triangulate
