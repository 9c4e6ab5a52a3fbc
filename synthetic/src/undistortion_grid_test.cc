#include "undistortion_grid.h"

#include <algorithm>
#include <cstdio>

#include <gtest/gtest.h>

#include "opticap/synthetic/seeded_random.h"

namespace opticap::synthetic {
namespace {

core::Camera RealisticCamera() {
  core::Camera camera;
  camera.image_size = {1280, 1024};
  camera.intrinsics = {1000.0, 1001.5, 652.3, 500.7, 0.0};
  camera.distortion.k1 = -0.08;
  camera.distortion.k2 = 0.01;
  camera.distortion.p1 = 5e-4;
  camera.distortion.p2 = -4e-4;
  return camera;
}

TEST(UndistortionGrid, DistortionJacobianMatchesFiniteDifferences) {
  core::Distortion distortion;
  distortion.k1 = -0.2;
  distortion.k2 = 0.05;
  distortion.p1 = 1e-3;
  distortion.p2 = -2e-3;
  distortion.k3 = 0.01;
  distortion.k4 = 0.03;
  distortion.k5 = -0.01;
  distortion.k6 = 0.002;
  const Eigen::Vector2d u(0.4, -0.3);
  constexpr double kStep = 1e-6;
  Eigen::Matrix2d numeric;
  numeric.col(0) = (distortion.Apply(u + Eigen::Vector2d(kStep, 0)) - distortion.Apply(u - Eigen::Vector2d(kStep, 0))) / (2 * kStep);
  numeric.col(1) = (distortion.Apply(u + Eigen::Vector2d(0, kStep)) - distortion.Apply(u - Eigen::Vector2d(0, kStep))) / (2 * kStep);
  EXPECT_LT((DistortionJacobian(distortion, u) - numeric).norm(), 1e-8);
  const Eigen::Vector2d distorted = distortion.Apply(u);
  EXPECT_LT((RemoveDistortionFrom(distortion, distorted, distorted) - u).norm(), 1e-13);
}

// The interpolated rays against exact per-sample undistortion
// (Camera::RayInCamera), over marker-sized boxes across the image, corners
// included; the error is reported in pixels (times the focal length).
TEST(UndistortionGrid, InterpolationErrorIsFarBelowAHundredthOfAPixel) {
  const core::Camera camera = RealisticCamera();
  SeededRandom random(4);
  UndistortionGrid grid;
  std::vector<double> xs(64), ys(64);
  double worst_px = 0.0;
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(-3.0, -3.0), Eigen::Vector2d(1260.0, 1000.0),
                                        Eigen::Vector2d(-3.0, 1000.0), Eigen::Vector2d(1260.0, -3.0),
                                        Eigen::Vector2d(640.0, 500.0), Eigen::Vector2d(300.2, 800.9)}) {
    const double size = 24.0;
    grid.Build(camera, corner.x(), corner.y(), corner.x() + size, corner.y() + size, 2.0);
    for (int k = 0; k < 400; ++k) {
      const Eigen::Vector2d pixel(corner.x() + random.Uniform(0.0, size), corner.y() + random.Uniform(0.0, size));
      const Eigen::Vector2d exact = camera.RayInCamera(pixel).head<2>();
      const Eigen::Vector2d error = grid.Undistorted(pixel.x(), pixel.y()) - exact;
      worst_px = std::max(worst_px, std::hypot(error.x() * camera.intrinsics.fx_px, error.y() * camera.intrinsics.fy_px));
    }
    // Rows of samples as the renderer walks them.
    for (int row = 0; row < 10; ++row) {
      const double y = corner.y() + 0.3 + 2.37 * row;
      grid.UndistortRow(y, corner.x() + 0.125, 0.25, 64, xs.data(), ys.data());
      for (int i = 0; i < 64; ++i) {
        const Eigen::Vector2d exact = camera.RayInCamera({corner.x() + 0.125 + 0.25 * i, y}).head<2>();
        worst_px = std::max(worst_px, std::hypot((xs[i] - exact.x()) * camera.intrinsics.fx_px,
                                                 (ys[i] - exact.y()) * camera.intrinsics.fy_px));
      }
    }
  }
  std::printf("undistortion grid (2 px spacing): max error %.2e px\n", worst_px);
  EXPECT_LT(worst_px, 1e-3);
}

}  // namespace
}  // namespace opticap::synthetic
