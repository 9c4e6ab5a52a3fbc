#pragma once
// What identification reads off a labelling template beforehand: which
// segments can be found on their own (seeds), the body's lateral axis, and
// for every segment the joint points it shares with its neighbours.

#include <vector>

#include <Eigen/Core>

#include "opticap/triangulate/labelling_template.h"

namespace opticap::triangulate {

// A joint a segment shares with a neighbour: a point fixed in both, in the
// reference pose. Placing the neighbour, via[0], places the point; when it
// cannot be placed, the next segments of `via` (further along the same way
// up or down the tree) stand in, as if the segments between were rigid.
struct SharedJoint {
  Eigen::Vector3d reference = Eigen::Vector3d::Zero();
  std::vector<int> via;
  // Per via: the largest angle the segment can turn against it (the sum of
  // the joints' turns between them, at most π).
  std::vector<double> max_turn_rad;
};

struct TemplateGeometry {
  // Per segment: found on its own, from the shape of three or more of its
  // markers, because no other segment has (nearly) the same shape; a segment
  // with a mirror twin (a left forearm, a right forearm) is told from it only
  // by where it hangs on the tree.
  std::vector<char> seed;
  // The markers a seed is matched by (at most four: its widest spread).
  std::vector<std::vector<int>> seed_markers;
  // Per segment, the joints it shares with its parent and its children.
  std::vector<std::vector<SharedJoint>> shared_joints;
  // Per segment, the nearest seed segment above it (itself for a seed), or
  // -1: its placement tells the body's left from its right.
  std::vector<int> side_reference;
  // Unit horizontal axis along which the reference pose is widest (the
  // T-pose's arms): left and right lie on either side of it.
  Eigen::Vector3d lateral_axis = Eigen::Vector3d::UnitX();
  // A point of the body's midline plane in the reference pose.
  Eigen::Vector3d midline_point = Eigen::Vector3d::Zero();
  // Per marker, its mirror image across the midline (LSHO for RSHO), or -1
  // for a marker on the midline or without one (RBAC).
  std::vector<int> mirror_marker;
};

TemplateGeometry AnalyseTemplate(const LabellingTemplate& labelling_template);

// Signed volume of the tetrahedron a, b, c, d (positive when d lies on the
// side of the plane a, b, c that (b − a) × (c − a) points to), over 6.
double SignedVolume(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                    const Eigen::Vector3d& d);

}  // namespace opticap::triangulate
