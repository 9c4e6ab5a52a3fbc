#include "opticap/triangulate/prepared_rig.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "opticap/core/error.h"
#include "test_ring_rig.h"

namespace opticap::triangulate {
namespace {

TEST(PreparedRig, NormalizedFromPixelMatchesTheCoreRay) {
  const core::Rig rig = testing::MakeRingRig();
  const PreparedRig prepared(rig);
  const core::Camera& camera = rig.cameras[2];
  double worst = 0.0;
  for (double y = -0.5; y < 1024; y += 31.7) {
    for (double x = -0.5; x < 1280; x += 29.3) {
      const std::optional<Eigen::Vector2d> n = prepared.Camera(2).NormalizedFromPixel({x, y});
      ASSERT_TRUE(n.has_value()) << x << " " << y;
      worst = std::max(worst, (*n - camera.RayInCamera({x, y}).head<2>()).norm());
    }
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(PreparedRig, PixelFromWorldMatchesTheCoreProjectionAndItsJacobianTheNumericOne) {
  const core::Rig rig = testing::MakeRingRig();
  const PreparedRig prepared(rig);
  const Eigen::Vector3d p_in_world(0.6, -0.4, 1.9);
  for (int c = 0; c < prepared.CameraCount(); ++c) {
    Eigen::Vector2d pixel;
    Eigen::Matrix<double, 2, 3> jacobian;
    ASSERT_TRUE(prepared.Camera(c).PixelFromWorld(p_in_world, &pixel, &jacobian));
    EXPECT_LT((pixel - *rig.cameras[static_cast<std::size_t>(c)].ProjectToPixel(p_in_world)).norm(), 1e-9);
    const double h = 1e-5;
    for (int axis = 0; axis < 3; ++axis) {
      Eigen::Vector2d plus, minus;
      ASSERT_TRUE(prepared.Camera(c).PixelFromWorld(p_in_world + h * Eigen::Vector3d::Unit(axis), &plus));
      ASSERT_TRUE(prepared.Camera(c).PixelFromWorld(p_in_world - h * Eigen::Vector3d::Unit(axis), &minus));
      const Eigen::Vector2d numeric = (plus - minus) / (2 * h);
      EXPECT_LT((jacobian.col(axis) - numeric).norm(), 1e-5 * numeric.norm()) << "camera " << c << " axis " << axis;
    }
  }
}

TEST(PreparedRig, EssentialMatrixRelatesTheRaysOfOnePoint) {
  const core::Rig rig = testing::MakeRingRig();
  const PreparedRig prepared(rig);
  const Eigen::Vector3d p_in_world(-0.3, 0.5, 0.8);
  for (int a = 0; a < prepared.CameraCount(); ++a) {
    for (int b = 0; b < prepared.CameraCount(); ++b) {
      if (a == b) continue;
      const auto normalized = [&](int c) {
        const PreparedCamera& camera = prepared.Camera(c);
        Eigen::Vector2d n;
        EXPECT_TRUE(camera.NormalizedFromWorld(p_in_world, &n));
        return Eigen::Vector3d(n.x(), n.y(), 1.0);
      };
      const Eigen::Vector3d na = normalized(a), nb = normalized(b);
      EXPECT_LT(std::abs(nb.dot(prepared.EssentialBFromA(a, b) * na)), 1e-12);
      // A point off the epipolar plane (camera centres and point) does not fit.
      const Eigen::Vector3d normal = (prepared.Camera(a).centre_in_world - p_in_world)
                                         .cross(prepared.Camera(b).centre_in_world - p_in_world)
                                         .normalized();
      const Eigen::Vector3d off = p_in_world + 0.05 * normal;
      const PreparedCamera& camera_b = prepared.Camera(b);
      const Eigen::Vector3d off_in_b = camera_b.cam_from_world_rotation * off + camera_b.cam_from_world_translation;
      EXPECT_GT(std::abs((off_in_b / off_in_b.z()).dot(prepared.EssentialBFromA(a, b) * na)), 1e-4);
    }
  }
}

TEST(PreparedRig, PointsBehindTheCameraOrFarOffAxisAreNotProjected) {
  const core::Rig rig = testing::MakeRingRig();
  const PreparedRig prepared(rig);
  const PreparedCamera& camera = prepared.Camera(0);
  Eigen::Vector2d pixel;
  const Eigen::Vector3d behind = camera.centre_in_world - (Eigen::Vector3d(0, 0, 1.25) - camera.centre_in_world);
  EXPECT_FALSE(camera.PixelFromWorld(behind, &pixel));
  // 80° off the optical axis: outside the distortion model's domain.
  const Eigen::Vector3d far_off = camera.cam_from_world_rotation.transpose() *
                                      (Eigen::Vector3d(std::tan(80.0 * 3.14159265 / 180.0), 0, 1) -
                                       camera.cam_from_world_translation);
  EXPECT_FALSE(camera.PixelFromWorld(far_off, &pixel));
  EXPECT_GT(camera.max_normalized_radius2, 0.5 * 0.5);
}

TEST(PreparedRig, MinPixelsPerNormalizedBoundsPixelDistances) {
  for (const core::Distortion& distortion :
       {core::Distortion{-0.1, 0.02, 2e-4, -1e-4, 0.0}, core::Distortion{-0.28, 0.09, 1e-3, 5e-4, -0.012},
        core::Distortion{0.05, 0.0, 0.0, 0.0, 0.0}}) {
    testing::RingRigOptions options;
    options.distortion = distortion;
    const PreparedRig prepared(testing::MakeRingRig(options));
    const PreparedCamera& camera = prepared.Camera(1);
    ASSERT_GT(camera.min_pixels_per_normalized, 0.0);
    EXPECT_LE(camera.min_pixels_per_normalized, camera.camera.intrinsics.fx_px);
    std::mt19937 random(3);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    const double radius = std::sqrt(camera.max_normalized_radius2);
    const auto pixel_of = [&camera](const Eigen::Vector2d& n) {
      const Eigen::Vector3d p_in_cam = 3.0 * Eigen::Vector3d(n.x(), n.y(), 1.0);
      const Eigen::Vector3d p_in_world =
          camera.cam_from_world_rotation.transpose() * (p_in_cam - camera.cam_from_world_translation);
      Eigen::Vector2d pixel;
      EXPECT_TRUE(camera.PixelFromWorld(p_in_world, &pixel));
      return pixel;
    };
    double tightest = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 5000; ++i) {
      Eigen::Vector2d a(unit(random), unit(random)), b = a + 0.01 * Eigen::Vector2d(unit(random), unit(random));
      if (a.norm() > 0.99 || b.norm() > 0.99) continue;
      a *= radius;
      b *= radius;
      tightest = std::min(tightest, (pixel_of(a) - pixel_of(b)).norm() / (a - b).norm());
    }
    EXPECT_GE(tightest, camera.min_pixels_per_normalized) << "k1 = " << distortion.k1;
  }
}

TEST(PreparedRig, RejectsAnInvalidRig) {
  core::Rig rig = testing::MakeRingRig();
  rig.cameras[1].intrinsics.fx_px = 0.0;
  EXPECT_THROW(PreparedRig{rig}, core::Error);
}

}  // namespace
}  // namespace opticap::triangulate
