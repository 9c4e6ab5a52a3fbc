#include "test_ring_rig.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <random>

namespace opticap::triangulate::testing {
namespace {

std::optional<Eigen::Vector2d> VisiblePixel(const core::Camera& camera, const Eigen::Vector3d& p_in_world) {
  const std::optional<Eigen::Vector2d> pixel = camera.ProjectToPixel(p_in_world);
  if (!pixel) return std::nullopt;
  const double margin_px = 1.0;
  if (pixel->x() < margin_px - 0.5 || pixel->y() < margin_px - 0.5 ||
      pixel->x() > camera.image_size.width_px - 0.5 - margin_px ||
      pixel->y() > camera.image_size.height_px - 0.5 - margin_px) {
    return std::nullopt;
  }
  return pixel;
}

}  // namespace

core::Rig MakeRingRig(const RingRigOptions& options) {
  core::Rig rig;
  rig.frame_rate_hz = 120.0;
  for (int i = 0; i < options.camera_count; ++i) {
    const double azimuth = 2.0 * std::numbers::pi * i / options.camera_count;
    const Eigen::Vector3d centre(options.target_in_world.x() + options.mount_distance_m * std::cos(azimuth),
                                 options.target_in_world.y() + options.mount_distance_m * std::sin(azimuth),
                                 options.mount_height_m);
    const Eigen::Vector3d z = (options.target_in_world - centre).normalized();
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Vector3d y = z.cross(x);
    Eigen::Matrix3d world_from_cam;
    world_from_cam << x, y, z;
    core::Camera camera;
    camera.id = core::CameraId(i);
    char name[16];
    std::snprintf(name, sizeof name, "cam%02d", i);
    camera.name = name;
    camera.image_size = options.image_size;
    camera.intrinsics = {options.fx_px, options.fx_px * 1.001, 0.5 * options.image_size.width_px + 3.0,
                         0.5 * options.image_size.height_px - 2.0};
    camera.distortion = options.distortion;
    camera.cam_from_world.rotation = Eigen::Quaterniond(world_from_cam.transpose());
    camera.cam_from_world.translation = -(world_from_cam.transpose() * centre);
    rig.cameras.push_back(camera);
  }
  return rig;
}

ProjectedFrame ProjectPoints(const core::Rig& rig, std::span<const Eigen::Vector3d> points, double noise_px,
                             std::uint32_t seed, std::int64_t frame) {
  std::mt19937 random(seed);
  std::normal_distribution<double> noise(0.0, noise_px > 0.0 ? noise_px : 1.0);
  ProjectedFrame out;
  for (const core::Camera& camera : rig.cameras) {
    core::CameraFrame camera_frame;
    camera_frame.camera = camera.id;
    camera_frame.frame = frame;
    std::vector<int> point_of_centroid;
    for (std::size_t p = 0; p < points.size(); ++p) {
      const std::optional<Eigen::Vector2d> pixel = VisiblePixel(camera, points[p]);
      if (!pixel) continue;
      core::Centroid centroid;
      centroid.position_px = *pixel;
      if (noise_px > 0.0) centroid.position_px += Eigen::Vector2d(noise(random), noise(random));
      centroid.diameter_px = 5.0;
      centroid.intensity = 1000.0;
      camera_frame.centroids.push_back(centroid);
      point_of_centroid.push_back(static_cast<int>(p));
    }
    out.frames.push_back(std::move(camera_frame));
    out.point_of_centroid.push_back(std::move(point_of_centroid));
  }
  return out;
}

std::vector<Eigen::Vector3d> RandomPoints(int count, const Eigen::Vector3d& centre, const Eigen::Vector3d& half_extent,
                                          double min_separation_m, std::uint32_t seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  while (static_cast<int>(points.size()) < count) {
    const Eigen::Vector3d u(unit(random), unit(random), unit(random));
    const Eigen::Vector3d p = centre + u.cwiseProduct(half_extent);
    bool far = true;
    for (const Eigen::Vector3d& q : points) far = far && (p - q).norm() >= min_separation_m;
    if (far) points.push_back(p);
  }
  return points;
}

int ViewCount(const core::Rig& rig, const Eigen::Vector3d& p_in_world) {
  int count = 0;
  for (const core::Camera& camera : rig.cameras) count += VisiblePixel(camera, p_in_world) ? 1 : 0;
  return count;
}

}  // namespace opticap::triangulate::testing
