#include "opticap/core/camera.h"

#include <random>

#include <gtest/gtest.h>

#include "opticap/core/rig.h"
#include "opticap/core/error.h"

namespace opticap::core {
namespace {

Camera MakeCamera() {
  Camera camera;
  camera.id = CameraId(0);
  camera.name = "cam00";
  camera.image_size = {1280, 1024};
  camera.intrinsics = {1400.0, 1402.0, 645.5, 508.25};
  camera.distortion = {-0.21, 0.09, 0.0007, -0.0004, -0.015};
  camera.cam_from_world.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  camera.cam_from_world.translation = {0.1, -0.2, 4.0};
  return camera;
}

TEST(Distortion, ApplyMatchesTheFormulaByHand) {
  const Distortion d{0.1, 0.01, 0.001, 0.002, 0.0001};
  const double x = 0.3, y = -0.2;
  const double r2 = x * x + y * y;
  const double radial = 1 + 0.1 * r2 + 0.01 * r2 * r2 + 0.0001 * r2 * r2 * r2;
  const Eigen::Vector2d expected(x * radial + 2 * 0.001 * x * y + 0.002 * (r2 + 2 * x * x),
                                 y * radial + 0.001 * (r2 + 2 * y * y) + 2 * 0.002 * x * y);
  EXPECT_NEAR((d.Apply({x, y}) - expected).norm(), 0.0, 1e-15);
}

TEST(Distortion, RemoveInvertsApplyOverTheImage) {
  const Camera camera = MakeCamera();
  std::mt19937 random(7);
  std::uniform_real_distribution<double> u(-0.45, 0.45), v(-0.36, 0.36);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector2d point(u(random), v(random));
    const Eigen::Vector2d round_trip = camera.distortion.Remove(camera.distortion.Apply(point));
    ASSERT_LT((round_trip - point).norm(), 1e-12) << point.transpose();
  }
}

TEST(Camera, ProjectionAndRayAgree) {
  const Camera camera = MakeCamera();
  const Eigen::Vector3d p_in_world(0.3, 0.1, -0.4);
  const auto pixel = camera.ProjectToPixel(p_in_world);
  ASSERT_TRUE(pixel.has_value());
  const Eigen::Vector3d p_in_cam = camera.cam_from_world * p_in_world;
  const Eigen::Vector3d ray = camera.RayInCamera(*pixel);
  EXPECT_NEAR((ray * p_in_cam.z() - p_in_cam).norm(), 0.0, 1e-10);
}

TEST(Camera, PrincipalPointProjectsFromTheOpticalAxis) {
  Camera camera = MakeCamera();
  const Eigen::Vector3d on_axis = camera.cam_from_world.Inverse() * Eigen::Vector3d(0, 0, 2.5);
  const Eigen::Vector2d pixel = *camera.ProjectToPixel(on_axis);
  EXPECT_NEAR(pixel.x(), 645.5, 1e-9);
  EXPECT_NEAR(pixel.y(), 508.25, 1e-9);
}

TEST(Camera, PointsBehindTheCameraDoNotProject) {
  const Camera camera = MakeCamera();
  const Eigen::Vector3d behind = camera.cam_from_world.Inverse() * Eigen::Vector3d(0.1, 0.1, -1.0);
  EXPECT_FALSE(camera.ProjectToPixel(behind).has_value());
}

TEST(Camera, InImageUsesPixelCentreConvention) {
  const Camera camera = MakeCamera();
  EXPECT_TRUE(camera.InImage({-0.5, -0.5}));
  EXPECT_FALSE(camera.InImage({-0.51, 0.0}));
  EXPECT_TRUE(camera.InImage({1279.49, 1023.49}));
  EXPECT_FALSE(camera.InImage({1279.5, 0.0}));
}

TEST(Rigid3, ComposesLeftToRight) {
  Rigid3 b_from_a{Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ())), {1, 2, 3}};
  Rigid3 c_from_b{Eigen::Quaterniond(Eigen::AngleAxisd(-1.1, Eigen::Vector3d::UnitX())), {0, -1, 0.5}};
  const Eigen::Vector3d p_in_a(0.2, -0.7, 1.9);
  EXPECT_NEAR(((c_from_b * b_from_a) * p_in_a - c_from_b * (b_from_a * p_in_a)).norm(), 0.0, 1e-14);
  EXPECT_NEAR((b_from_a.Inverse() * (b_from_a * p_in_a) - p_in_a).norm(), 0.0, 1e-14);
}

TEST(Rig, CheckRejectsInconsistentCameras) {
  Rig rig;
  rig.cameras.push_back(MakeCamera());
  EXPECT_NO_THROW(rig.Check());
  rig.cameras[0].intrinsics.fx_px = 0.0;
  EXPECT_THROW(rig.Check(), Error);
  rig.cameras[0] = MakeCamera();
  rig.cameras.push_back(MakeCamera());
  EXPECT_THROW(rig.Check(), Error);  // id 0 twice
  rig.cameras[1].id = CameraId(1);
  EXPECT_THROW(rig.Check(), Error);  // name twice
  rig.cameras[1].name = "cam01";
  EXPECT_NO_THROW(rig.Check());
}

}  // namespace
}  // namespace opticap::core
