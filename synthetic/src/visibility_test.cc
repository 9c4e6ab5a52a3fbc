#include "opticap/synthetic/visibility.h"

#include <gtest/gtest.h>

#include "opticap/core/error.h"

namespace opticap::synthetic {
namespace {

// At the world origin looking along +z (world and camera frames coincide).
core::Camera TestCamera() {
  core::Camera camera;
  camera.name = "test";
  camera.image_size = {1280, 1024};
  camera.intrinsics = {1000.0, 1000.0, 639.5, 511.5, 0.0};
  camera.distortion.k1 = -0.08;
  camera.distortion.k2 = 0.01;
  return camera;
}

MarkerSphere Marker(double x, double y, double z) {
  MarkerSphere marker;
  marker.p_in_world = {x, y, z};
  return marker;
}

Capsule CapsuleAlongX(double y, double z, double radius_m) {
  return {Eigen::Vector3d(-0.2, y, z), Eigen::Vector3d(0.2, y, z), radius_m};
}

TEST(Visibility, CapsuleBetweenCameraAndMarkerHidesIt) {
  const core::Camera camera = TestCamera();
  const MarkerSphere markers[] = {Marker(0.0, 0.0, 4.0)};
  const Capsule capsules[] = {CapsuleAlongX(0.0, 2.0, 0.05)};
  VisibilityOptions options;
  EXPECT_EQ(ComputeVisibility(camera, markers, capsules, options)[0], MarkerVisibility::kOccludedByBody);
  options.body_occlusion = false;
  EXPECT_EQ(ComputeVisibility(camera, markers, capsules, options)[0], MarkerVisibility::kVisible);
}

TEST(Visibility, MarkerJustBesideACapsuleIsVisible) {
  const core::Camera camera = TestCamera();
  const MarkerSphere markers[] = {Marker(0.0, 0.0, 4.0)};
  const Capsule beside[] = {CapsuleAlongX(0.052, 2.0, 0.05)};
  EXPECT_EQ(ComputeVisibility(camera, markers, beside, {})[0], MarkerVisibility::kVisible);
  const Capsule grazing[] = {CapsuleAlongX(0.048, 2.0, 0.05)};
  EXPECT_EQ(ComputeVisibility(camera, markers, grazing, {})[0], MarkerVisibility::kOccludedByBody);
  // A capsule's rounded end: beside it, then across the line of sight.
  const Capsule end_on[] = {{Eigen::Vector3d(0.06, 0.0, 2.0), Eigen::Vector3d(0.4, 0.0, 2.0), 0.05}};
  EXPECT_EQ(ComputeVisibility(camera, markers, end_on, {})[0], MarkerVisibility::kVisible);
  const Capsule end_in[] = {{Eigen::Vector3d(0.04, 0.0, 2.0), Eigen::Vector3d(0.4, 0.0, 2.0), 0.05}};
  EXPECT_EQ(ComputeVisibility(camera, markers, end_in, {})[0], MarkerVisibility::kOccludedByBody);
}

TEST(Visibility, MarkerOnTheSkinIsSeenFromItsSideOnly) {
  const core::Camera camera = TestCamera();
  // A limb along x at 4.05 m, radius 4.3 cm; markers sit on its surface,
  // their centres 5 cm from the axis.
  const Capsule limb[] = {CapsuleAlongX(0.0, 4.05, 0.043)};
  const MarkerSphere facing[] = {Marker(0.0, 0.0, 4.0)};
  const MarkerSphere away[] = {Marker(0.0, 0.0, 4.1)};
  EXPECT_EQ(ComputeVisibility(camera, facing, limb, {})[0], MarkerVisibility::kVisible);
  EXPECT_EQ(ComputeVisibility(camera, away, limb, {})[0], MarkerVisibility::kOccludedByBody);
}

// The marker whose centre projects to `pixel`, `depth_m` in front of the camera.
MarkerSphere MarkerAtPixel(const core::Camera& camera, const Eigen::Vector2d& pixel, double depth_m) {
  MarkerSphere marker;
  marker.p_in_world = depth_m * camera.RayInCamera(pixel);
  return marker;
}

TEST(Visibility, MarkersBehindTheCameraOrOutsideTheImage) {
  const core::Camera camera = TestCamera();
  const MarkerSphere markers[] = {
      Marker(0.0, 0.0, -1.0),                            // behind
      Marker(0.5, 0.0, 0.0),                             // in the camera's centre plane
      MarkerAtPixel(camera, {1300.0, 500.0}, 2.0),       // right of the image
      MarkerAtPixel(camera, {-0.2, 500.0}, 2.0),         // inside, but within the 1 px margin
      MarkerAtPixel(camera, {1278.9, 1022.9}, 2.0),      // within the margin of the far corner
      MarkerAtPixel(camera, {1278.4, 1022.4}, 2.0),      // just inside it
      Marker(30.0, 1.0, 1.0),                            // far off axis, where the lens model folds back
      Marker(0.1, -0.05, 3.0),                           // plainly visible
  };
  const std::vector<MarkerVisibility> v = ComputeVisibility(camera, markers, {}, {});
  EXPECT_EQ(v[0], MarkerVisibility::kBehindCamera);
  EXPECT_EQ(v[1], MarkerVisibility::kBehindCamera);
  EXPECT_EQ(v[2], MarkerVisibility::kOutsideImage);
  EXPECT_EQ(v[3], MarkerVisibility::kOutsideImage);
  EXPECT_EQ(v[4], MarkerVisibility::kOutsideImage);
  EXPECT_EQ(v[5], MarkerVisibility::kVisible);
  EXPECT_EQ(v[6], MarkerVisibility::kOutsideImage);
  EXPECT_EQ(v[7], MarkerVisibility::kVisible);
  VisibilityOptions no_margin;
  no_margin.image_margin_px = 0.0;
  EXPECT_EQ(ComputeVisibility(camera, markers, {}, no_margin)[3], MarkerVisibility::kVisible);
}

TEST(Visibility, FarMarkerNearlyOnTheRayOfANearerOneIsOccluded) {
  const core::Camera camera = TestCamera();
  const MarkerSphere markers[] = {Marker(0.0, 0.0, 4.0), Marker(0.0008, 0.0, 2.0)};
  VisibilityOptions options;
  std::vector<MarkerVisibility> v = ComputeVisibility(camera, markers, {}, options);
  EXPECT_EQ(v[0], MarkerVisibility::kOccludedByMarker);
  EXPECT_EQ(v[1], MarkerVisibility::kVisible);
  options.marker_occlusion = false;
  v = ComputeVisibility(camera, markers, {}, options);
  EXPECT_EQ(v[0], MarkerVisibility::kVisible);
}

TEST(Visibility, PartlyCoveredMarkerFollowsTheFraction) {
  const core::Camera camera = TestCamera();
  // Far: angular radius 7 mm / 4 m; near: 7 mm / 2 m, its centre offset so
  // that it covers about a third of the far one's image.
  const double far_radius = 0.007 / 4.0;
  const double near_radius = 0.007 / 2.0;
  const double gap = far_radius + near_radius - 0.7 * far_radius;  // overlap 0.7 far radii deep
  const MarkerSphere markers[] = {Marker(0.0, 0.0, 4.0), Marker(2.0 * gap, 0.0, 2.0)};
  VisibilityOptions options;
  EXPECT_EQ(ComputeVisibility(camera, markers, {}, options)[0], MarkerVisibility::kVisible);
  options.marker_occlusion_fraction = 0.2;
  EXPECT_EQ(ComputeVisibility(camera, markers, {}, options)[0], MarkerVisibility::kOccludedByMarker);
  // Two such markers on either side cover more than half together.
  const MarkerSphere three[] = {Marker(0.0, 0.0, 4.0), Marker(2.0 * gap, 0.0, 2.0), Marker(-2.0 * gap, 0.0, 2.0)};
  EXPECT_EQ(ComputeVisibility(camera, three, {}, {})[0], MarkerVisibility::kOccludedByMarker);
  // A farther marker never hides a nearer one.
  EXPECT_EQ(ComputeVisibility(camera, three, {}, {})[1], MarkerVisibility::kVisible);
}

TEST(Visibility, NamesAndOptions) {
  EXPECT_EQ(ToString(MarkerVisibility::kVisible), "visible");
  EXPECT_EQ(ToString(MarkerVisibility::kBehindCamera), "behind_camera");
  EXPECT_EQ(ToString(MarkerVisibility::kOutsideImage), "outside_image");
  EXPECT_EQ(ToString(MarkerVisibility::kOccludedByBody), "occluded_by_body");
  EXPECT_EQ(ToString(MarkerVisibility::kOccludedByMarker), "occluded_by_marker");
  VisibilityOptions options;
  options.marker_occlusion_fraction = 1.5;
  EXPECT_THROW(options.Check(), core::Error);
  options = VisibilityOptions();
  options.image_margin_px = -1.0;
  EXPECT_THROW(ComputeVisibility(TestCamera(), {}, {}, options), core::Error);
}

}  // namespace
}  // namespace opticap::synthetic
