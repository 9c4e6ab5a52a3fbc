#pragma once
// Motion: a pose per frame for one skeleton. A pose is one local rotation per
// joint (R_i, relative to the parent's frame, the identity in the reference
// pose) and one local translation per joint: for a root, its position in the
// world; for any other joint, its offset from the parent in the parent's
// frame, normally the skeleton's offset (BVH position channels on a non-root
// joint replace it).

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "opticap/core/skeleton.h"

namespace opticap::core {

struct Pose {
  std::vector<Eigen::Quaterniond> local_rotations;
  std::vector<Eigen::Vector3d> local_translations;

  // The reference pose: identity rotations, translations = skeleton offsets
  // (a root stands at its offset).
  static Pose Reference(const Skeleton& skeleton);

  const Eigen::Vector3d& root_translation() const { return local_translations.front(); }
};

struct Motion {
  double rate_hz = 0.0;
  std::vector<Pose> frames;

  int FrameCount() const { return static_cast<int>(frames.size()); }
};

}  // namespace opticap::core
