#include "opticap/core/camera.h"

#include <cmath>

namespace opticap::core {

Eigen::Matrix3d Intrinsics::Matrix() const {
  Eigen::Matrix3d k;
  k << fx_px, skew, cx_px, 0.0, fy_px, cy_px, 0.0, 0.0, 1.0;
  return k;
}

Distortion Distortion::FromCoefficients(const double* coefficients, int count) {
  Distortion d;
  double* fields[] = {&d.k1, &d.k2, &d.p1, &d.p2, &d.k3, &d.k4, &d.k5, &d.k6};
  for (int i = 0; i < count && i < 8; ++i) *fields[i] = coefficients[i];
  return d;
}

Eigen::Vector2d Distortion::Apply(const Eigen::Vector2d& undistorted) const {
  const double x = undistorted.x();
  const double y = undistorted.y();
  const double r2 = x * x + y * y;
  const double r4 = r2 * r2;
  const double r6 = r4 * r2;
  const double radial = (1.0 + k1 * r2 + k2 * r4 + k3 * r6) / (1.0 + k4 * r2 + k5 * r4 + k6 * r6);
  return {x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
          y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y};
}

Eigen::Vector2d Distortion::Remove(const Eigen::Vector2d& distorted) const {
  // Start from the distorted point, then Newton steps on Apply(u) - d = 0
  // with a numeric 2x2 Jacobian; converges in a few steps for real lenses.
  Eigen::Vector2d u = distorted;
  constexpr double kStep = 1e-7;
  for (int iteration = 0; iteration < 30; ++iteration) {
    const Eigen::Vector2d residual = Apply(u) - distorted;
    if (residual.squaredNorm() < 1e-30) break;
    Eigen::Matrix2d jacobian;
    jacobian.col(0) = (Apply(u + Eigen::Vector2d(kStep, 0.0)) - Apply(u - Eigen::Vector2d(kStep, 0.0))) / (2 * kStep);
    jacobian.col(1) = (Apply(u + Eigen::Vector2d(0.0, kStep)) - Apply(u - Eigen::Vector2d(0.0, kStep))) / (2 * kStep);
    const double determinant = jacobian.determinant();
    if (!std::isfinite(determinant) || std::abs(determinant) < 1e-12) break;
    u -= jacobian.inverse() * residual;
  }
  return u;
}

Eigen::Vector3d Camera::CentreInWorld() const { return cam_from_world.Inverse().translation; }

Eigen::Vector2d Camera::PixelFromCamera(const Eigen::Vector3d& p_in_cam) const {
  const Eigen::Vector2d normalised(p_in_cam.x() / p_in_cam.z(), p_in_cam.y() / p_in_cam.z());
  const Eigen::Vector2d distorted = distortion.Apply(normalised);
  return {intrinsics.fx_px * distorted.x() + intrinsics.skew * distorted.y() + intrinsics.cx_px,
          intrinsics.fy_px * distorted.y() + intrinsics.cy_px};
}

std::optional<Eigen::Vector2d> Camera::ProjectToPixel(const Eigen::Vector3d& p_in_world) const {
  const Eigen::Vector3d p_in_cam = cam_from_world * p_in_world;
  if (!(p_in_cam.z() > 0.0)) return std::nullopt;
  return PixelFromCamera(p_in_cam);
}

Eigen::Vector3d Camera::RayInCamera(const Eigen::Vector2d& pixel) const {
  const double y = (pixel.y() - intrinsics.cy_px) / intrinsics.fy_px;
  const double x = (pixel.x() - intrinsics.cx_px - intrinsics.skew * y) / intrinsics.fx_px;
  const Eigen::Vector2d undistorted = distortion.Remove({x, y});
  return {undistorted.x(), undistorted.y(), 1.0};
}

bool Camera::InImage(const Eigen::Vector2d& pixel) const {
  return pixel.x() >= -0.5 && pixel.y() >= -0.5 && pixel.x() < image_size.width_px - 0.5 &&
         pixel.y() < image_size.height_px - 0.5;
}

}  // namespace opticap::core
