#pragma once
// Retargeting: a motion of one skeleton (A) re-expressed on another (B)
// whose reference pose or proportions differ, joint by joint through a
// name map, so that each mapped segment of B points in the world where A's
// does.
//
// Both skeletons' rotations are relative to their own reference pose (the
// zero pose, core/motion.h). In B's reference pose segment i lies turned by
// a constant G_i against A's segment i in A's reference pose (G_i carries
// A's reference bone directions onto B's; the identity where the two rest
// alike). A frame of A's motion then gives B's world orientations
// W_i^B = W_i^A · G_iᵀ, and its local rotations R_i^B = W_p(i)^Bᵀ · W_i^B
// (p(i) the parent); where A and B have the same joints, that is
//   R_i^B = G_p(i) · R_i^A · G_iᵀ.
// The root's position is scaled by the ratio of the two roots' heights
// above their lowest joint (the feet) at rest. A joint of B with no joint of A keeps its reference rotation
// relative to its parent; joints of A between two mapped ones still turn
// what follows them.

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "opticap/core/motion.h"
#include "opticap/core/skeleton.h"

namespace opticap::solve {

// Pairs (joint of A, joint of B) by name; empty means every joint of B
// whose name A has too.
struct JointMap {
  std::vector<std::pair<std::string, std::string>> a_to_b;
};

struct Retargeting {
  std::vector<int> a_of_b;                      // per joint of B: its joint of A, -1 when none
  std::vector<Eigen::Quaterniond> b_from_a_rest;  // per joint of B: G_i
  double root_scale = 1.0;                      // B's root height above its feet over A's
};

// The constant part: which joint is which and each G_i, from the reference
// bone directions (to the children that are mapped too; a rigid fit of
// them where there are several, the parent's G for a leaf). Throws
// core::Error when a name in the map is in neither skeleton, a joint is
// mapped twice, or the roots are not mapped to each other.
Retargeting MakeRetargeting(const core::Skeleton& a, const core::Skeleton& b, const JointMap& map = {});

// A's motion on B. Throws core::Error when a pose does not fit A.
core::Motion Retarget(const core::Skeleton& a, const core::Motion& motion, const core::Skeleton& b,
                      const Retargeting& retargeting);

}  // namespace opticap::solve
