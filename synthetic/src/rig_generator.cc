#include "opticap/synthetic/rig_generator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include <Eigen/Geometry>

#include "opticap/core/error.h"
#include "opticap/synthetic/seeded_random.h"

namespace opticap::synthetic {
namespace {

constexpr int kMaxCameraCount = 1000;
constexpr int kMaxDistortionDraws = 1000;

double Radians(double degrees) { return degrees * std::numbers::pi / 180.0; }

void RequireRigOption(bool condition, const std::string& problem) {
  if (!condition) throw core::Error("rig options: " + problem);
}

bool IsFinite(double value) { return std::isfinite(value); }

std::string CameraName(int index) {
  char name[16];
  std::snprintf(name, sizeof(name), "cam%02d", index);
  return name;
}

// cam_from_world of a camera at `centre_in_world` whose optical axis (+z)
// points at `target_in_world`, image x axis horizontal (x = z × up), then
// rolled by `roll_rad` about the optical axis.
core::Rigid3 LookAt(const Eigen::Vector3d& centre_in_world, const Eigen::Vector3d& target_in_world,
                    double roll_rad) {
  const Eigen::Vector3d z_in_world = (target_in_world - centre_in_world).normalized();
  const Eigen::Vector3d x_in_world = z_in_world.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y_in_world = z_in_world.cross(x_in_world);
  Eigen::Matrix3d world_from_cam;
  world_from_cam << x_in_world, y_in_world, z_in_world;
  const Eigen::Matrix3d cam_from_world =
      Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() * world_from_cam.transpose();
  core::Rigid3 transform;
  transform.rotation = Eigen::Quaterniond(cam_from_world).normalized();
  transform.translation = -(transform.rotation * centre_in_world);
  return transform;
}

// Whether the radial part of a 5-coefficient distortion is a lens that does
// not fold: r_d(r) = r (1 + k1 r² + k2 r⁴ + k3 r⁶) rises with slope at least
// kMinRadialSlope from the centre until it passes `radius_distorted`.
bool RadialMapIsMonotone(const core::Distortion& d, double radius_distorted) {
  constexpr double kMinRadialSlope = 0.4;
  constexpr double kStep = 1e-3;
  for (double r = 0.0; r < 10.0; r += kStep) {
    const double r2 = r * r;
    const double slope = 1.0 + r2 * (3.0 * d.k1 + r2 * (5.0 * d.k2 + r2 * 7.0 * d.k3));
    if (slope < kMinRadialSlope) return false;
    if (r * (1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3))) > radius_distorted) return true;
  }
  return false;
}

std::string Label(const core::Camera& camera, std::size_t index) {
  return "camera " + std::to_string(index) + " ('" + camera.name + "')";
}

}  // namespace

void RigOptions::Check() const {
  RequireRigOption(camera_count >= 1 && camera_count <= kMaxCameraCount,
          "camera_count must be in [1, " + std::to_string(kMaxCameraCount) + "]");
  RequireRigOption(volume.size_m.allFinite() && (volume.size_m.array() > 0.0).all(), "volume sides must be positive");
  RequireRigOption(image_size.width_px > 0 && image_size.height_px > 0, "image size must be positive");
  RequireRigOption(IsFinite(horizontal_fov_deg) && horizontal_fov_deg > 1.0 && horizontal_fov_deg < 170.0,
          "horizontal_fov_deg must be in (1, 170)");
  RequireRigOption(IsFinite(mount_distance_m) && mount_distance_m > 0.0, "mount_distance_m must be positive");
  RequireRigOption(IsFinite(mount_height_m), "mount_height_m must be finite");
  RequireRigOption(IsFinite(principal_point_offset_px) && principal_point_offset_px >= 0.0,
          "principal_point_offset_px must be >= 0");
  RequireRigOption(IsFinite(focal_jitter) && focal_jitter >= 0.0 && focal_jitter < 0.5, "focal_jitter must be in [0, 0.5)");
  RequireRigOption(IsFinite(k1_min) && IsFinite(k1_max) && k1_min <= k1_max, "k1 range is empty or not finite");
  RequireRigOption(IsFinite(k2_min) && IsFinite(k2_max) && k2_min <= k2_max, "k2 range is empty or not finite");
  RequireRigOption(IsFinite(k3_min) && IsFinite(k3_max) && k3_min <= k3_max, "k3 range is empty or not finite");
  RequireRigOption(IsFinite(tangential_min) && IsFinite(tangential_max) && tangential_min >= 0.0 &&
              tangential_min <= tangential_max,
          "tangential range must satisfy 0 <= min <= max");
  RequireRigOption(IsFinite(frame_rate_hz) && frame_rate_hz > 0.0, "frame_rate_hz must be positive");
  RequireRigOption(IsFinite(max_time_offset_s) && max_time_offset_s >= 0.0, "max_time_offset_s must be >= 0");
  RequireRigOption(IsFinite(placement_jitter_m) && placement_jitter_m >= 0.0 && placement_jitter_m < mount_distance_m,
          "placement_jitter_m must be in [0, mount_distance_m)");
  RequireRigOption(IsFinite(roll_jitter_deg) && roll_jitter_deg >= 0.0 && roll_jitter_deg <= 45.0,
          "roll_jitter_deg must be in [0, 45]");
}

core::Rig GenerateRig(const RigOptions& options, std::uint64_t seed) {
  options.Check();
  const SeededRandom rig_random(seed);
  const Eigen::Vector3d target_in_world = options.volume.Centre();
  const double width = options.image_size.width_px;
  const double height = options.image_size.height_px;
  const double nominal_focal_px = 0.5 * width / std::tan(0.5 * Radians(options.horizontal_fov_deg));

  core::Rig rig;
  rig.frame_rate_hz = options.frame_rate_hz;
  for (int i = 0; i < options.camera_count; ++i) {
    SeededRandom random = rig_random.Fork(static_cast<std::uint64_t>(i));
    core::Camera camera;
    camera.id = core::CameraId(i);
    camera.name = CameraName(i);
    camera.image_size = options.image_size;

    // Every value is drawn in a fixed order whatever the options, the radial
    // distortion last (it may be drawn more than once), so one option does
    // not shift the draws of another.
    const double jitter = options.placement_jitter_m;
    const Eigen::Vector3d mount_jitter(random.Uniform(-jitter, jitter), random.Uniform(-jitter, jitter),
                                       random.Uniform(-jitter, jitter));
    const double roll_rad = Radians(random.Uniform(-options.roll_jitter_deg, options.roll_jitter_deg));
    const double fx = nominal_focal_px * (1.0 + random.Uniform(-options.focal_jitter, options.focal_jitter));
    const double fy = fx * (1.0 + 0.1 * random.Uniform(-options.focal_jitter, options.focal_jitter));
    const double offset = options.principal_point_offset_px;
    const double cx = 0.5 * width + random.Uniform(-offset, offset);
    const double cy = 0.5 * height + random.Uniform(-offset, offset);
    const double p1 = random.Uniform(options.tangential_min, options.tangential_max);
    const double p2 = random.Uniform(options.tangential_min, options.tangential_max);
    const double p1_sign = random.Uniform() < 0.5 ? -1.0 : 1.0;
    const double p2_sign = random.Uniform() < 0.5 ? -1.0 : 1.0;
    const double time_offset_s = random.Uniform(-options.max_time_offset_s, options.max_time_offset_s);
    // The radial terms are drawn again (from the camera's own stream, so
    // still fixed by the seed) until the lens does not fold before 1.2 times
    // the distorted radius of the image's farthest corner: every pixel then
    // has exactly one ray, as on a real lens.
    const double corner_radius = std::hypot((std::max(cx + 0.5, width - 0.5 - cx)) / fx,
                                            (std::max(cy + 0.5, height - 0.5 - cy)) / fy);
    core::Distortion distortion;
    bool monotone = false;
    for (int attempt = 0; attempt < kMaxDistortionDraws && !monotone; ++attempt) {
      distortion.k1 = random.Uniform(options.k1_min, options.k1_max);
      distortion.k2 = random.Uniform(options.k2_min, options.k2_max);
      distortion.k3 = random.Uniform(options.k3_min, options.k3_max);
      monotone = !options.distortion || RadialMapIsMonotone(distortion, 1.2 * corner_radius);
    }
    distortion.p1 = p1_sign * p1;
    distortion.p2 = p2_sign * p2;
    if (!monotone) {
      throw core::Error("rig options: the distortion ranges give camera " + camera.name +
                        " a lens that folds inside its image; narrow k1..k3 or the field of view");
    }

    const double azimuth_rad = 2.0 * std::numbers::pi * i / options.camera_count;
    const Eigen::Vector3d mount_in_world(options.mount_distance_m * std::cos(azimuth_rad),
                                         options.mount_distance_m * std::sin(azimuth_rad), options.mount_height_m);
    const Eigen::Vector3d centre_in_world = mount_in_world + mount_jitter;
    if ((centre_in_world - target_in_world).head<2>().norm() < 1e-6) {
      throw core::Error("rig options: camera " + camera.name + " would stand right above the volume centre");
    }
    camera.cam_from_world = LookAt(centre_in_world, target_in_world, roll_rad);
    camera.intrinsics = {fx, fy, cx, cy, 0.0};
    if (options.distortion) camera.distortion = distortion;
    camera.time_offset_s = options.max_time_offset_s > 0.0 ? time_offset_s : 0.0;
    rig.cameras.push_back(std::move(camera));
  }
  rig.Check();
  CheckRigSeesVolume(rig, options.volume);
  return rig;
}

void CheckRigSeesVolume(const core::Rig& rig, const CaptureVolume& volume) {
  const Eigen::Vector3d centre_in_world = volume.Centre();
  for (std::size_t i = 0; i < rig.cameras.size(); ++i) {
    const core::Camera& camera = rig.cameras[i];
    const std::string label = Label(camera, i);
    const core::Intrinsics& k = camera.intrinsics;
    if (!IsFinite(k.fx_px) || !IsFinite(k.fy_px) || !(k.fx_px > 0.0) || !(k.fy_px > 0.0)) {
      throw core::Error(label + ": focal length must be positive and finite");
    }
    if (camera.image_size.width_px <= 0 || camera.image_size.height_px <= 0) {
      throw core::Error(label + ": image size must be positive");
    }
    bool finite = IsFinite(k.cx_px) && IsFinite(k.cy_px) && IsFinite(k.skew) && IsFinite(camera.time_offset_s) &&
                  camera.cam_from_world.translation.allFinite() && camera.cam_from_world.rotation.coeffs().allFinite();
    for (const double coefficient : camera.distortion.Coefficients()) finite = finite && IsFinite(coefficient);
    if (!finite) throw core::Error(label + ": parameters are not finite");
    if (!(std::abs(camera.cam_from_world.rotation.norm() - 1.0) < 1e-9)) {
      throw core::Error(label + ": rotation is not a unit quaternion");
    }
    const Eigen::Vector3d centre_in_cam = camera.cam_from_world * centre_in_world;
    if (!(centre_in_cam.z() > 0.0)) {
      throw core::Error(label + ": the volume centre is behind the camera");
    }
    const Eigen::Vector2d pixel = camera.PixelFromCamera(centre_in_cam);
    if (!pixel.allFinite() || !camera.InImage(pixel)) {
      throw core::Error(label + ": the volume centre projects outside the image");
    }
  }
}

}  // namespace opticap::synthetic
