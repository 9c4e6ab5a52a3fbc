#include "undistortion_grid.h"

#include <algorithm>
#include <cmath>

namespace opticap::synthetic {

Eigen::Matrix2d DistortionJacobian(const core::Distortion& d, const Eigen::Vector2d& undistorted) {
  const double x = undistorted.x();
  const double y = undistorted.y();
  const double r2 = x * x + y * y;
  const double numerator = 1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  const double denominator = 1.0 + r2 * (d.k4 + r2 * (d.k5 + r2 * d.k6));
  const double dnumerator = d.k1 + r2 * (2.0 * d.k2 + 3.0 * r2 * d.k3);
  const double ddenominator = d.k4 + r2 * (2.0 * d.k5 + 3.0 * r2 * d.k6);
  const double radial = numerator / denominator;
  // d radial / d r²
  const double dradial = (dnumerator * denominator - numerator * ddenominator) / (denominator * denominator);
  const double off_diagonal = 2.0 * x * y * dradial + 2.0 * d.p1 * x + 2.0 * d.p2 * y;
  Eigen::Matrix2d jacobian;
  jacobian << radial + 2.0 * x * x * dradial + 2.0 * d.p1 * y + 6.0 * d.p2 * x, off_diagonal,  //
      off_diagonal, radial + 2.0 * y * y * dradial + 6.0 * d.p1 * y + 2.0 * d.p2 * x;
  return jacobian;
}

Eigen::Vector2d RemoveDistortionFrom(const core::Distortion& distortion, const Eigen::Vector2d& distorted,
                                     const Eigen::Vector2d& guess) {
  Eigen::Vector2d u = guess;
  for (int iteration = 0; iteration < 12; ++iteration) {
    const Eigen::Vector2d residual = distortion.Apply(u) - distorted;
    if (residual.squaredNorm() < 1e-30) return u;
    const Eigen::Matrix2d jacobian = DistortionJacobian(distortion, u);
    const double determinant = jacobian.determinant();
    if (!std::isfinite(determinant) || std::abs(determinant) < 1e-12) break;
    u -= jacobian.inverse() * residual;
  }
  if ((distortion.Apply(u) - distorted).squaredNorm() < 1e-26) return u;
  return distortion.Remove(distorted);
}

Eigen::Vector2d DistortedFromPixel(const core::Intrinsics& intrinsics, const Eigen::Vector2d& pixel) {
  const double y = (pixel.y() - intrinsics.cy_px) / intrinsics.fy_px;
  const double x = (pixel.x() - intrinsics.cx_px - intrinsics.skew * y) / intrinsics.fx_px;
  return {x, y};
}

void UndistortionGrid::Build(const core::Camera& camera, double x_min_px, double y_min_px, double x_max_px,
                             double y_max_px, double spacing_px) {
  x_min_px_ = x_min_px;
  y_min_px_ = y_min_px;
  spacing_px_ = spacing_px;
  columns_ = std::max(2, static_cast<int>(std::ceil((x_max_px - x_min_px) / spacing_px)) + 1);
  rows_ = std::max(2, static_cast<int>(std::ceil((y_max_px - y_min_px) / spacing_px)) + 1);
  nodes_.resize(static_cast<std::size_t>(rows_) * columns_ * 2);
  Eigen::Vector2d guess = DistortedFromPixel(camera.intrinsics, {x_min_px, y_min_px});
  for (int row = 0; row < rows_; ++row) {
    for (int column = 0; column < columns_; ++column) {
      const Eigen::Vector2d pixel(x_min_px + column * spacing_px, y_min_px + row * spacing_px);
      const Eigen::Vector2d distorted = DistortedFromPixel(camera.intrinsics, pixel);
      // Start from the node to the left, or above at the start of a row.
      if (column == 0 && row > 0) {
        const double* above = &nodes_[static_cast<std::size_t>(row - 1) * columns_ * 2];
        guess = {above[0], above[1]};
      }
      const Eigen::Vector2d undistorted = RemoveDistortionFrom(camera.distortion, distorted, guess);
      double* node = &nodes_[(static_cast<std::size_t>(row) * columns_ + column) * 2];
      node[0] = undistorted.x();
      node[1] = undistorted.y();
      guess = undistorted;
    }
  }
}

Eigen::Vector2d UndistortionGrid::Undistorted(double x_px, double y_px) const {
  const double gx = (x_px - x_min_px_) / spacing_px_;
  const double gy = (y_px - y_min_px_) / spacing_px_;
  const int column = std::clamp(static_cast<int>(std::floor(gx)), 0, columns_ - 2);
  const int row = std::clamp(static_cast<int>(std::floor(gy)), 0, rows_ - 2);
  const double s = gx - column;
  const double t = gy - row;
  const double* n00 = &nodes_[(static_cast<std::size_t>(row) * columns_ + column) * 2];
  const double* n10 = n00 + 2;
  const double* n01 = n00 + 2 * columns_;
  const double* n11 = n01 + 2;
  Eigen::Vector2d result;
  for (int i = 0; i < 2; ++i) {
    result[i] = (1.0 - t) * ((1.0 - s) * n00[i] + s * n10[i]) + t * ((1.0 - s) * n01[i] + s * n11[i]);
  }
  return result;
}

void UndistortionGrid::UndistortRow(double y_px, double x0_px, double step_px, int count, double* x, double* y) {
  const double gy = (y_px - y_min_px_) / spacing_px_;
  const int row = std::clamp(static_cast<int>(std::floor(gy)), 0, rows_ - 2);
  const double t = gy - row;
  row_blend_.resize(static_cast<std::size_t>(columns_) * 2);
  const double* upper = &nodes_[static_cast<std::size_t>(row) * columns_ * 2];
  const double* lower = upper + 2 * columns_;
  for (int i = 0; i < 2 * columns_; ++i) row_blend_[i] = (1.0 - t) * upper[i] + t * lower[i];
  // Walk the samples cell by cell: within a cell x and y change by a
  // constant step.
  int i = 0;
  while (i < count) {
    const double gx = (x0_px + i * step_px - x_min_px_) / spacing_px_;
    const int column = std::clamp(static_cast<int>(std::floor(gx)), 0, columns_ - 2);
    const double* left = &row_blend_[static_cast<std::size_t>(column) * 2];
    const double dx = left[2] - left[0];
    const double dy = left[3] - left[1];
    // Samples of this cell: those with gx below column + 1 (all the rest
    // when this is the last cell).
    const double cell_end_px = x_min_px_ + (column + 1) * spacing_px_;
    int end = count;
    if (column < columns_ - 2) {
      end = std::min(count, std::max(i + 1, static_cast<int>(std::ceil((cell_end_px - x0_px) / step_px))));
    }
    const double s_step = step_px / spacing_px_;
    double s = (x0_px + i * step_px - x_min_px_) / spacing_px_ - column;
    for (; i < end; ++i, s += s_step) {
      x[i] = left[0] + s * dx;
      y[i] = left[1] + s * dy;
    }
  }
}

}  // namespace opticap::synthetic
