#pragma once
// The camera model: pinhole intrinsics, OpenCV distortion, and the camera's
// pose cam_from_world. Camera frame as OpenCV's (x right, y down, z forward);
// pixel (0,0) is the centre of the top-left pixel. See docs/conventions.md.

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "opticap/core/ids.h"
#include "opticap/core/rigid3.h"

namespace opticap::core {

struct ImageSize {
  int width_px = 0;
  int height_px = 0;

  friend bool operator==(const ImageSize&, const ImageSize&) = default;
};

struct Intrinsics {
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  double skew = 0.0;  // OpenCV's K[0][1]; 0 for every camera opticap models

  Eigen::Matrix3d Matrix() const;
};

// OpenCV's rational distortion model. With k4 = k5 = k6 = 0 it is the
// 5-coefficient model (k1, k2, p1, p2, k3); all zero is no distortion.
//   r² = x² + y²
//   radial = (1 + k1 r² + k2 r⁴ + k3 r⁶) / (1 + k4 r² + k5 r⁴ + k6 r⁶)
//   x' = x radial + 2 p1 x y + p2 (r² + 2 x²)
//   y' = y radial + p1 (r² + 2 y²) + 2 p2 x y
struct Distortion {
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0, k3 = 0.0;
  double k4 = 0.0, k5 = 0.0, k6 = 0.0;

  // Coefficients in OpenCV's order: 5 when k4..k6 are zero, else 8.
  std::array<double, 8> Coefficients() const { return {k1, k2, p1, p2, k3, k4, k5, k6}; }
  int CoefficientCount() const { return (k4 != 0.0 || k5 != 0.0 || k6 != 0.0) ? 8 : 5; }
  static Distortion FromCoefficients(const double* coefficients, int count);

  // Normalised image coordinates (z = 1 plane) in, distorted ones out.
  Eigen::Vector2d Apply(const Eigen::Vector2d& undistorted) const;
  // Inverse of Apply by fixed-point iteration refined with Gauss-Newton;
  // accurate to ~1e-12 inside the image for realistic lenses.
  Eigen::Vector2d Remove(const Eigen::Vector2d& distorted) const;
};

// What a calibration measured of a camera: opticap writes it to the rig file
// (docs/formats.md, "Rig file") and reads it back; absent for a rig that no
// calibration of opticap's made.
struct CameraCalibrationQuality {
  double image_rms_px = 0.0;      // RMS reprojection error of the image points used
  double world_rms_mm = 0.0;      // RMS distance of those points' rays from their 3D points
  std::int64_t observations = 0;  // image points used
  // Share of the image that the calibration's points covered, 0..1: the
  // cells of a 10 x 8 grid over the image holding at least one point.
  double coverage = 0.0;
  // 1 sigma of the camera centre along the world's x, y and z (mm), and of
  // its orientation about those axes (degrees), from the solution's
  // covariance.
  Eigen::Vector3d position_sigma_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d orientation_sigma_deg = Eigen::Vector3d::Zero();
};

struct Camera {
  CameraId id;
  std::string name;
  ImageSize image_size;
  Intrinsics intrinsics;
  Distortion distortion;
  Rigid3 cam_from_world;
  // When this camera exposes frame f: at f / frame rate + time_offset_s on
  // the rig's clock. 0 for a synchronised rig; a few hundred microseconds
  // for cameras that are not hardware-triggered together.
  double time_offset_s = 0.0;
  std::optional<CameraCalibrationQuality> calibration;

  Eigen::Vector3d CentreInWorld() const;

  // Pixel of a world point; std::nullopt when the point is not in front of
  // the camera (z <= 0 in the camera frame). Does not check the image bounds.
  std::optional<Eigen::Vector2d> ProjectToPixel(const Eigen::Vector3d& p_in_world) const;
  // Pixel of a point given in the camera frame (z > 0 required by callers).
  Eigen::Vector2d PixelFromCamera(const Eigen::Vector3d& p_in_cam) const;
  // Unit-free normalised ray (x, y, 1) in the camera frame through a pixel,
  // with distortion removed.
  Eigen::Vector3d RayInCamera(const Eigen::Vector2d& pixel) const;
  bool InImage(const Eigen::Vector2d& pixel) const;
};

}  // namespace opticap::core
