#pragma once
// The rays through a small rectangle of pixels, for the marker renderer:
// normalised undistorted coordinates on a grid of nodes, each undistorted
// exactly, interpolated bilinearly in between. Undistorting every subsample
// by Newton iteration would dominate the render time; over a grid two
// pixels apart the interpolation error of a realistic lens is below 1e-4 px
// (undistortion_grid_test measures it).

#include <vector>

#include <Eigen/Core>

#include "opticap/core/camera.h"

namespace opticap::synthetic {

// The Jacobian of Distortion::Apply at an undistorted point.
Eigen::Matrix2d DistortionJacobian(const core::Distortion& distortion, const Eigen::Vector2d& undistorted);

// Inverse of Distortion::Apply by Newton iteration with the analytic
// Jacobian, started from `guess` (a nearby solution converges in two or
// three steps). Falls back to Distortion::Remove when it does not converge.
Eigen::Vector2d RemoveDistortionFrom(const core::Distortion& distortion, const Eigen::Vector2d& distorted,
                                     const Eigen::Vector2d& guess);

// Normalised distorted coordinates of a pixel (the inverse of the camera
// matrix, skew included).
Eigen::Vector2d DistortedFromPixel(const core::Intrinsics& intrinsics, const Eigen::Vector2d& pixel);

class UndistortionGrid {
 public:
  // Nodes every spacing_px pixels from (x_min_px, y_min_px) until they pass
  // (x_max_px, y_max_px).
  void Build(const core::Camera& camera, double x_min_px, double y_min_px, double x_max_px, double y_max_px,
             double spacing_px);

  // Normalised undistorted coordinates at a pixel inside the grid.
  Eigen::Vector2d Undistorted(double x_px, double y_px) const;

  // The same at `count` pixels (x0_px + i · step_px, y_px), i = 0..count-1,
  // into x[i], y[i] (not const: it keeps the blended row of nodes).
  void UndistortRow(double y_px, double x0_px, double step_px, int count, double* x, double* y);

 private:
  double x_min_px_ = 0.0;
  double y_min_px_ = 0.0;
  double spacing_px_ = 1.0;
  int columns_ = 0;
  int rows_ = 0;
  std::vector<double> nodes_;      // rows × columns × (x, y)
  std::vector<double> row_blend_;  // one row of nodes blended for UndistortRow
};

}  // namespace opticap::synthetic
