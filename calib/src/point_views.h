#pragma once
// One point from its views in calibrated cameras (internal to calib): the
// wand's markers and the L-frame's are triangulated the same way.

#include <span>

#include <Eigen/Core>

namespace opticap::calib::internal {

// A view of a point: the camera's cam_from_rig (rotation, translation), the
// point's undistorted normalised image coordinates (x/z, y/z), and the
// focal length (pixels) that scales image errors to pixels.
struct PointView {
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
  Eigen::Vector2d normalized;
  double focal_px = 1.0;
};

// Linear triangulation (rows of x·z − X = 0, y·z − Y = 0, each
// normalised), then up to 5 Gauss-Newton steps on the focal-scaled
// normalised image error. Stops early when a point falls behind a camera.
Eigen::Vector3d TriangulatePointViews(std::span<const PointView> views);

}  // namespace opticap::calib::internal
