#include "opticap/triangulate/point_triangulation.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "opticap/core/error.h"
#include "test_ring_rig.h"

namespace opticap::triangulate {
namespace {

PointRay RayOf(const PreparedRig& rig, int camera, const Eigen::Vector2d& pixel_px) {
  PointRay ray;
  ray.camera = camera;
  ray.pixel_px = pixel_px;
  ray.normalized = *rig.Camera(camera).NormalizedFromPixel(pixel_px);
  ray.direction_in_world = rig.Camera(camera).RayDirectionInWorld(ray.normalized);
  return ray;
}

std::vector<PointRay> RaysOf(const PreparedRig& rig, const Eigen::Vector3d& p_in_world, double noise_px = 0.0,
                             std::uint32_t seed = 3) {
  std::mt19937 random(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<PointRay> rays;
  for (int c = 0; c < rig.CameraCount(); ++c) {
    Eigen::Vector2d pixel;
    if (!rig.Camera(c).PixelFromWorld(p_in_world, &pixel)) continue;
    rays.push_back(RayOf(rig, c, pixel + noise_px * Eigen::Vector2d(noise(random), noise(random))));
  }
  return rays;
}

class PointTriangulationTest : public ::testing::Test {
 protected:
  PreparedRig rig_{testing::MakeRingRig()};
};

TEST_F(PointTriangulationTest, DltAndRefinementAreExactForExactRays) {
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 0, 1.25), Eigen::Vector3d(0.9, -0.7, 0.1),
                                   Eigen::Vector3d(-0.8, 0.95, 2.2)}) {
    const std::vector<PointRay> rays = RaysOf(rig_, p);
    ASSERT_GE(rays.size(), 2u);
    const std::optional<Eigen::Vector3d> dlt = TriangulateDlt(rig_, rays);
    ASSERT_TRUE(dlt.has_value());
    EXPECT_LT((*dlt - p).norm(), 1e-9);
    EXPECT_LT((RefinePoint(rig_, rays, *dlt, 10) - p).norm(), 1e-9);
    // Two rays are enough.
    EXPECT_LT((*TriangulateDlt(rig_, std::span(rays).first(2)) - p).norm(), 1e-9);
  }
}

TEST_F(PointTriangulationTest, RefinementConvergesFromAFarStartAndLowersTheReprojectionError) {
  const Eigen::Vector3d p(0.3, 0.2, 1.0);
  const std::vector<PointRay> rays = RaysOf(rig_, p, 0.5);
  const Eigen::Vector3d dlt = *TriangulateDlt(rig_, rays);
  const auto cost = [&](const Eigen::Vector3d& q) {
    double sum = 0.0;
    for (const PointRay& ray : rays) sum += std::pow(MeasureRay(rig_, ray, q).reprojection_px, 2);
    return sum;
  };
  const Eigen::Vector3d refined = RefinePoint(rig_, rays, dlt, 10);
  EXPECT_LE(cost(refined), cost(dlt));
  const Eigen::Vector3d from_far = RefinePoint(rig_, rays, p + Eigen::Vector3d(0.05, -0.04, 0.03), 20);
  EXPECT_LT((from_far - refined).norm(), 1e-8);
  // At the minimum the gradient vanishes: moving along any axis costs more.
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_GE(cost(refined + 1e-5 * Eigen::Vector3d::Unit(axis)), cost(refined));
    EXPECT_GE(cost(refined - 1e-5 * Eigen::Vector3d::Unit(axis)), cost(refined));
  }
}

TEST_F(PointTriangulationTest, ParallelRaysHaveNoPoint) {
  const std::vector<PointRay> rays = RaysOf(rig_, Eigen::Vector3d(0.1, 0.1, 1.0));
  const PointRay same[] = {rays[0], rays[0]};
  EXPECT_FALSE(TriangulateDlt(rig_, same).has_value());
  EXPECT_FALSE(HasRayAngle(same, 1e-3));
  EXPECT_FALSE(TriangulateDlt(rig_, std::span(rays).first(1)).has_value());
}

TEST_F(PointTriangulationTest, TriangulateRaysDropsTheRayThatFailsTheGates) {
  const Eigen::Vector3d p(-0.2, 0.4, 1.5);
  std::vector<PointRay> rays = RaysOf(rig_, p);
  ASSERT_GE(rays.size(), 4u);
  const int moved_camera = rays[1].camera;
  rays[1] = RayOf(rig_, moved_camera, rays[1].pixel_px + Eigen::Vector2d(12.0, -7.0));
  TriangulationOptions options;
  const std::optional<TriangulatedPoint> point = TriangulateRays(rig_, rays, 3, options, true);
  ASSERT_TRUE(point.has_value());
  EXPECT_EQ(point->ray_count, static_cast<int>(rays.size()) - 1);
  EXPECT_EQ(rays.back().camera, moved_camera);
  EXPECT_LT((point->p_in_world - p).norm(), 1e-9);
  EXPECT_LT(point->residual_m, 1e-9);
  EXPECT_LT(point->reprojection_rms_px, 1e-6);
  // Needing all the rays, it fails.
  EXPECT_FALSE(TriangulateRays(rig_, rays, static_cast<int>(rays.size()), options, true).has_value());
}

TEST_F(PointTriangulationTest, ResidualIsTheRmsRayDistance) {
  const Eigen::Vector3d p(0.5, 0.5, 0.5);
  std::vector<PointRay> rays = RaysOf(rig_, p, 0.3, 11);
  const std::optional<TriangulatedPoint> point = TriangulateRays(rig_, rays, 2, TriangulationOptions{}, true);
  ASSERT_TRUE(point.has_value());
  ASSERT_EQ(point->ray_count, static_cast<int>(rays.size()));
  double distance2 = 0.0, reprojection2 = 0.0;
  for (const PointRay& ray : rays) {
    const Eigen::Vector3d centre = rig_.Camera(ray.camera).centre_in_world;
    const Eigen::Vector3d to_point = point->p_in_world - centre;
    distance2 += (to_point - to_point.dot(ray.direction_in_world) * ray.direction_in_world).squaredNorm();
    reprojection2 += std::pow(MeasureRay(rig_, ray, point->p_in_world).reprojection_px, 2);
  }
  EXPECT_NEAR(point->residual_m, std::sqrt(distance2 / rays.size()), 1e-12);
  EXPECT_NEAR(point->reprojection_rms_px, std::sqrt(reprojection2 / rays.size()), 1e-12);
  EXPECT_GT(point->residual_m, 1e-5);  // 0.3 px of noise is ~0.1 mm
}

TEST(TriangulationOptions, CheckRejectsOptionsOutOfRange) {
  EXPECT_NO_THROW(TriangulationOptions{}.Check());
  TriangulationOptions options;
  options.max_ray_distance_m = 0.0;
  EXPECT_THROW(options.Check(), core::Error);
  options = {};
  options.min_rays_continue = 1;
  EXPECT_THROW(options.Check(), core::Error);
  options = {};
  options.min_rays_new = 2;
  options.min_rays_continue = 3;
  EXPECT_THROW(options.Check(), core::Error);
  options = {};
  options.epipolar_gate_px = -1.0;
  EXPECT_THROW(options.Check(), core::Error);
  options = {};
  options.min_ray_angle_deg = 90.0;
  EXPECT_THROW(options.Check(), core::Error);
}

}  // namespace
}  // namespace opticap::triangulate
