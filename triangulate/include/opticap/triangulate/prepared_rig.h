#pragma once
// A rig prepared for reconstruction: per camera the quantities every frame
// needs (rotation, centre, K⁻¹, the distortion model's domain) and per
// camera pair the essential matrix that gates correspondences. Built once per
// rig and shared read-only by any number of reconstructions.
//
// Rays are handled as undistorted normalised coordinates n = (x/z, y/z) of a
// point in the camera frame. The essential matrix relates those directly;
// a fundamental matrix would relate pixels only of cameras without
// distortion, so none is kept.

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "opticap/core/camera.h"
#include "opticap/core/rig.h"

namespace opticap::triangulate {

struct PreparedCamera {
  core::Camera camera;
  Eigen::Matrix3d cam_from_world_rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d cam_from_world_translation = Eigen::Vector3d::Zero();
  Eigen::Vector3d centre_in_world = Eigen::Vector3d::Zero();
  Eigen::Matrix3d k_inverse = Eigen::Matrix3d::Identity();
  // Squared radius (normalised coordinates) up to which the distortion map is
  // one-to-one and which covers the image: 1.2 times the radius of the image
  // corners, less where the radial map folds earlier. Points beyond it are
  // not projected (a folding model would bring them back into the image).
  double max_normalized_radius2 = 0.0;
  // Within that domain, two points a normalised distance d apart project at
  // least d · min_pixels_per_normalized pixels apart (a bound from the
  // distortion's Jacobian), so a search in pixels can be narrowed to one in
  // normalised coordinates. 0 when the lens gives no such bound.
  double min_pixels_per_normalized = 0.0;

  // Undistorted normalised coordinates of a pixel, by Newton's method on the
  // distortion map with its analytic Jacobian; std::nullopt when the pixel
  // lies outside the model's domain or the iteration does not converge.
  std::optional<Eigen::Vector2d> NormalizedFromPixel(const Eigen::Vector2d& pixel_px) const;

  // Pixel of a world point with the full camera model; false when the point
  // is not in front of the camera or outside the model's domain. With
  // dpixel_dpoint, also the 2×3 Jacobian of the pixel with respect to the
  // world point (analytic, distortion included).
  bool PixelFromWorld(const Eigen::Vector3d& p_in_world, Eigen::Vector2d* pixel_px,
                      Eigen::Matrix<double, 2, 3>* dpixel_dpoint = nullptr) const;

  // Undistorted normalised coordinates of a world point (the pinhole part
  // of PixelFromWorld); false when PixelFromWorld would be.
  bool NormalizedFromWorld(const Eigen::Vector3d& p_in_world, Eigen::Vector2d* normalized) const;

  // Unit direction in the world frame of the ray through undistorted
  // normalised coordinates n.
  Eigen::Vector3d RayDirectionInWorld(const Eigen::Vector2d& normalized) const;
};

class PreparedRig {
 public:
  // Throws core::Error when rig.Check() fails.
  explicit PreparedRig(const core::Rig& rig);

  int CameraCount() const { return static_cast<int>(cameras_.size()); }
  const PreparedCamera& Camera(int index) const { return cameras_[static_cast<std::size_t>(index)]; }

  // E = [t]× R of b_from_a: n_bᵀ E n_a = 0 (homogeneous n = (x, y, 1)) for
  // the rays of one point in cameras a and b.
  const Eigen::Matrix3d& EssentialBFromA(int a, int b) const {
    return essential_b_from_a_[static_cast<std::size_t>(b * CameraCount() + a)];
  }

 private:
  std::vector<PreparedCamera> cameras_;
  std::vector<Eigen::Matrix3d> essential_b_from_a_;  // [b * n + a]
};

}  // namespace opticap::triangulate
