#include "ray_reach.h"

#include <algorithm>

namespace opticap::synthetic {

double MaxRayReach(const core::Camera& camera) {
  const double w = camera.image_size.width_px - 0.5;
  const double h = camera.image_size.height_px - 0.5;
  double reach = 0.0;
  // Corners and edge midpoints, as fractions of the width and height.
  constexpr double kBorder[8][2] = {{0, 0}, {1, 0}, {0, 1}, {1, 1}, {0.5, 0}, {0.5, 1}, {0, 0.5}, {1, 0.5}};
  for (const auto& fraction : kBorder) {
    const Eigen::Vector2d pixel(-0.5 + fraction[0] * (w + 0.5), -0.5 + fraction[1] * (h + 0.5));
    reach = std::max(reach, camera.RayInCamera(pixel).head<2>().norm());
  }
  return 1.25 * reach + 0.05;
}

}  // namespace opticap::synthetic
