#pragma once
// One frame's observed markers, in the model's marker order: where each is
// (world, metres) and whether it was seen at all.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace opticap::solve {

struct FrameMarkers {
  std::vector<Eigen::Vector3d> marker_in_world;  // per model marker; meaningless where not seen
  std::vector<std::uint8_t> seen;                // per model marker: 1 seen, 0 not

  explicit FrameMarkers(int marker_count = 0)
      : marker_in_world(marker_count, Eigen::Vector3d::Zero()), seen(marker_count, 0) {}
  int SeenCount() const;
};

}  // namespace opticap::solve
