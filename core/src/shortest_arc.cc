#include "opticap/core/shortest_arc.h"

namespace opticap::core {

Eigen::Quaterniond ShortestArcRotation(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  return Eigen::Quaterniond::FromTwoVectors(from, to);
}

}  // namespace opticap::core
