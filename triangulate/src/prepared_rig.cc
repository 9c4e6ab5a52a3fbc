#include "opticap/triangulate/prepared_rig.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/LU>

namespace opticap::triangulate {
namespace {

// The distortion map of core::Distortion::Apply (docs/conventions.md) and,
// when ddistorted_dundistorted is not null, its 2×2 Jacobian with respect to
// the undistorted point:
//   R(r²) = num / den, num = 1 + k1 r² + k2 r⁴ + k3 r⁶, den = 1 + k4 r² + k5 r⁴ + k6 r⁶
//   ∂x'/∂x = R + 2x² R' + 2 p1 y + 6 p2 x      ∂x'/∂y = 2xy R' + 2 p1 x + 2 p2 y
//   ∂y'/∂y = R + 2y² R' + 6 p1 y + 2 p2 x      ∂y'/∂x = ∂x'/∂y
// with R' = dR/d(r²) = (num' den − num den') / den².
Eigen::Vector2d Distort(const core::Distortion& d, const Eigen::Vector2d& undistorted,
                        Eigen::Matrix2d* ddistorted_dundistorted = nullptr) {
  const double x = undistorted.x();
  const double y = undistorted.y();
  const double r2 = x * x + y * y;
  const double num = 1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  const double den = 1.0 + r2 * (d.k4 + r2 * (d.k5 + r2 * d.k6));
  const double inverse_den = 1.0 / den;
  const double radial = num * inverse_den;
  if (ddistorted_dundistorted != nullptr) {
    const double dnum = d.k1 + r2 * (2.0 * d.k2 + 3.0 * r2 * d.k3);
    const double dden = d.k4 + r2 * (2.0 * d.k5 + 3.0 * r2 * d.k6);
    const double dradial = (dnum - radial * dden) * inverse_den;
    const double cross = 2.0 * x * y * dradial + 2.0 * d.p1 * x + 2.0 * d.p2 * y;
    Eigen::Matrix2d& jacobian = *ddistorted_dundistorted;
    jacobian(0, 0) = radial + 2.0 * x * x * dradial + 2.0 * d.p1 * y + 6.0 * d.p2 * x;
    jacobian(0, 1) = cross;
    jacobian(1, 0) = cross;
    jacobian(1, 1) = radial + 2.0 * y * y * dradial + 6.0 * d.p1 * y + 2.0 * d.p2 * x;
  }
  return {x * radial + 2.0 * d.p1 * x * y + d.p2 * (r2 + 2.0 * x * x),
          y * radial + d.p1 * (r2 + 2.0 * y * y) + 2.0 * d.p2 * x * y};
}

// The radius up to which the radial map r ↦ r R(r²) rises (is one-to-one)
// and which reaches 1.2 times the distorted radius of the image corners.
double MaxNormalizedRadius(const PreparedCamera& prepared) {
  const core::Camera& camera = prepared.camera;
  const double w = camera.image_size.width_px;
  const double h = camera.image_size.height_px;
  double corner_radius = 0.0;
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(w - 0.5, -0.5),
                                       Eigen::Vector2d(-0.5, h - 0.5), Eigen::Vector2d(w - 0.5, h - 0.5)}) {
    const Eigen::Vector3d n = prepared.k_inverse * corner.homogeneous();
    corner_radius = std::max(corner_radius, n.head<2>().norm());
  }
  const double target = 1.2 * corner_radius;
  core::Distortion radial_only = camera.distortion;
  radial_only.p1 = radial_only.p2 = 0.0;
  // Scan far enough for strong barrel lenses (which compress the corners).
  const double limit = 4.0 * target + 1.0;
  const int steps = 4000;
  double previous = 0.0;
  for (int i = 1; i <= steps; ++i) {
    const double r = limit * i / steps;
    const double distorted = Distort(radial_only, {r, 0.0}).x();
    if (!(distorted > previous)) return limit * (i - 1) / steps;  // folds (or den hit a pole)
    if (distorted >= target) return r;
    previous = distorted;
  }
  return limit;
}

// A lower bound on |pixel(a) − pixel(b)| / |a − b| for undistorted points
// a, b within max_radius. The distortion's Jacobian is symmetric; its radial
// part has eigenvalues R(r²) and d(r R)/dr, and the tangential part moves
// them by at most 12 (|p1| + |p2|) r (Weyl). When the smallest eigenvalue m
// is positive along the segment from a to b (the domain is a disc, so the
// segment stays in it), (D(a) − D(b))·(a − b) ≥ m |a − b|², so
// |D(a) − D(b)| ≥ m |a − b|; K's smallest singular value then scales it to
// pixels. 0 when no positive bound holds.
double MinPixelsPerNormalized(const PreparedCamera& prepared, double max_radius) {
  const core::Camera& camera = prepared.camera;
  core::Distortion radial_only = camera.distortion;
  radial_only.p1 = radial_only.p2 = 0.0;
  double smallest = std::numeric_limits<double>::infinity();
  const int steps = 1000;
  for (int i = 0; i <= steps; ++i) {
    Eigen::Matrix2d jacobian;
    Distort(radial_only, {max_radius * i / steps, 0.0}, &jacobian);
    smallest = std::min({smallest, jacobian(0, 0), jacobian(1, 1)});
  }
  // The scan samples the radius; keep a margin for what lies between samples.
  const double tangential = std::abs(camera.distortion.p1) + std::abs(camera.distortion.p2);
  const double m = 0.95 * smallest - 12.0 * tangential * max_radius;
  if (!(m > 0.05)) return 0.0;
  const core::Intrinsics& k = camera.intrinsics;
  // For K₂ = [fx s; 0 fy]: σ_min σ_max = fx fy and σ_max ≤ max(fx, fy) + |s|.
  return m * k.fx_px * k.fy_px / (std::max(k.fx_px, k.fy_px) + std::abs(k.skew));
}

}  // namespace

bool PreparedCamera::NormalizedFromWorld(const Eigen::Vector3d& p_in_world, Eigen::Vector2d* normalized) const {
  const Eigen::Vector3d p_in_cam = cam_from_world_rotation * p_in_world + cam_from_world_translation;
  if (!(p_in_cam.z() > 0.0)) return false;
  *normalized = p_in_cam.head<2>() / p_in_cam.z();
  return normalized->squaredNorm() <= max_normalized_radius2;
}

std::optional<Eigen::Vector2d> PreparedCamera::NormalizedFromPixel(const Eigen::Vector2d& pixel_px) const {
  const Eigen::Vector2d distorted = (k_inverse * pixel_px.homogeneous()).head<2>();
  if (!distorted.allFinite()) return std::nullopt;
  // Newton's method on D(u) = d, from one fixed-point step u = d / R(|d|²)
  // that removes most of the radial part. A step is halved only while it
  // makes the residual worse (strong lenses far off axis).
  const Eigen::Vector2d once = Distort(camera.distortion, distorted);
  const double radial = distorted.squaredNorm() > 0.0 ? once.norm() / distorted.norm() : 1.0;
  Eigen::Vector2d u = radial > 0.5 && radial < 2.0 ? Eigen::Vector2d(distorted / radial) : distorted;
  Eigen::Matrix2d jacobian;
  Eigen::Vector2d residual = Distort(camera.distortion, u, &jacobian) - distorted;
  double residual2 = residual.squaredNorm();
  for (int iteration = 0; iteration < 20 && residual2 > 1e-30; ++iteration) {
    if (!(std::abs(jacobian.determinant()) > 1e-12)) return std::nullopt;
    Eigen::Vector2d step = jacobian.inverse() * residual;
    Eigen::Matrix2d trial_jacobian;
    Eigen::Vector2d trial_residual = Distort(camera.distortion, u - step, &trial_jacobian) - distorted;
    for (int halving = 0; halving < 10 && !(trial_residual.squaredNorm() < residual2); ++halving) {
      step *= 0.5;
      trial_residual = Distort(camera.distortion, u - step, &trial_jacobian) - distorted;
    }
    if (!(trial_residual.squaredNorm() < residual2)) break;  // at the limit of double precision
    u -= step;
    residual = trial_residual;
    residual2 = trial_residual.squaredNorm();
    jacobian = trial_jacobian;
  }
  if (!(residual2 < 1e-20) || !(u.squaredNorm() <= max_normalized_radius2)) return std::nullopt;
  return u;
}

bool PreparedCamera::PixelFromWorld(const Eigen::Vector3d& p_in_world, Eigen::Vector2d* pixel_px,
                                    Eigen::Matrix<double, 2, 3>* dpixel_dpoint) const {
  const Eigen::Vector3d p_in_cam = cam_from_world_rotation * p_in_world + cam_from_world_translation;
  if (!(p_in_cam.z() > 0.0)) return false;
  const double inverse_z = 1.0 / p_in_cam.z();
  const Eigen::Vector2d normalized = p_in_cam.head<2>() * inverse_z;
  if (!(normalized.squaredNorm() <= max_normalized_radius2)) return false;
  Eigen::Matrix2d ddistorted_dnormalized;
  const Eigen::Vector2d distorted =
      Distort(camera.distortion, normalized, dpixel_dpoint != nullptr ? &ddistorted_dnormalized : nullptr);
  const core::Intrinsics& k = camera.intrinsics;
  *pixel_px = {k.fx_px * distorted.x() + k.skew * distorted.y() + k.cx_px, k.fy_px * distorted.y() + k.cy_px};
  if (dpixel_dpoint != nullptr) {
    // d pixel / d p_in_cam = K₂ · ∂distorted/∂n · ∂n/∂p_in_cam, with
    // ∂n/∂p_in_cam = [1/z, 0, −x/z²; 0, 1/z, −y/z²] (x, y of n), then · R.
    Eigen::Matrix2d dpixel_dnormalized;
    dpixel_dnormalized.row(0) = k.fx_px * ddistorted_dnormalized.row(0) + k.skew * ddistorted_dnormalized.row(1);
    dpixel_dnormalized.row(1) = k.fy_px * ddistorted_dnormalized.row(1);
    Eigen::Matrix<double, 2, 3> dpixel_dcam;
    dpixel_dcam.leftCols<2>() = dpixel_dnormalized * inverse_z;
    dpixel_dcam.col(2) = -(dpixel_dnormalized * normalized) * inverse_z;
    dpixel_dpoint->noalias() = dpixel_dcam * cam_from_world_rotation;
  }
  return true;
}

Eigen::Vector3d PreparedCamera::RayDirectionInWorld(const Eigen::Vector2d& normalized) const {
  return (cam_from_world_rotation.transpose() * normalized.homogeneous()).normalized();
}

PreparedRig::PreparedRig(const core::Rig& rig) {
  rig.Check();
  cameras_.reserve(rig.cameras.size());
  for (const core::Camera& camera : rig.cameras) {
    PreparedCamera prepared;
    prepared.camera = camera;
    prepared.cam_from_world_rotation = camera.cam_from_world.rotation.normalized().toRotationMatrix();
    prepared.cam_from_world_translation = camera.cam_from_world.translation;
    prepared.centre_in_world = -(prepared.cam_from_world_rotation.transpose() * prepared.cam_from_world_translation);
    prepared.k_inverse = camera.intrinsics.Matrix().inverse();
    const double max_radius = MaxNormalizedRadius(prepared);
    prepared.max_normalized_radius2 = max_radius * max_radius;
    prepared.min_pixels_per_normalized = MinPixelsPerNormalized(prepared, max_radius);
    cameras_.push_back(std::move(prepared));
  }
  const int n = CameraCount();
  essential_b_from_a_.assign(static_cast<std::size_t>(n * n), Eigen::Matrix3d::Zero());
  for (int b = 0; b < n; ++b) {
    for (int a = 0; a < n; ++a) {
      if (a == b) continue;
      const PreparedCamera& ca = Camera(a);
      const PreparedCamera& cb = Camera(b);
      const Eigen::Matrix3d rotation = cb.cam_from_world_rotation * ca.cam_from_world_rotation.transpose();
      const Eigen::Vector3d translation = cb.cam_from_world_translation - rotation * ca.cam_from_world_translation;
      Eigen::Matrix3d cross;
      cross << 0.0, -translation.z(), translation.y(), translation.z(), 0.0, -translation.x(), -translation.y(),
          translation.x(), 0.0;
      essential_b_from_a_[static_cast<std::size_t>(b * n + a)] = cross * rotation;
    }
  }
}

}  // namespace opticap::triangulate
