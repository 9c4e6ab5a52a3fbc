#include "point_views.h"

#include <Eigen/LU>

namespace opticap::calib::internal {

Eigen::Vector3d TriangulatePointViews(std::span<const PointView> views) {
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (const PointView& view : views) {
    for (int axis = 0; axis < 2; ++axis) {
      const double n = view.normalized[axis];
      Eigen::Vector3d a = n * view.rotation.row(2).transpose() - view.rotation.row(axis).transpose();
      double b = view.translation[axis] - n * view.translation.z();
      const double scale = 1.0 / a.norm();
      normal.noalias() += (a * scale) * (a * scale).transpose();
      rhs += (a * scale) * (b * scale);
    }
  }
  Eigen::Vector3d p = normal.fullPivLu().solve(rhs);
  for (int iteration = 0; iteration < 5; ++iteration) {
    Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
    Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
    for (const PointView& view : views) {
      const Eigen::Vector3d q = view.rotation * p + view.translation;
      if (!(q.z() > 1e-9)) return p;
      const double iz = 1.0 / q.z();
      const Eigen::Vector2d r = view.focal_px * (Eigen::Vector2d(q.x() * iz, q.y() * iz) - view.normalized);
      Eigen::Matrix<double, 2, 3> dq;
      dq << iz, 0.0, -q.x() * iz * iz, 0.0, iz, -q.y() * iz * iz;
      const Eigen::Matrix<double, 2, 3> j = view.focal_px * dq * view.rotation;
      jtj.noalias() += j.transpose() * j;
      jtr.noalias() += j.transpose() * r;
    }
    const Eigen::Vector3d step = jtj.fullPivLu().solve(jtr);
    if (!step.allFinite()) break;
    p -= step;
    if (step.norm() < 1e-12) break;
  }
  return p;
}

}  // namespace opticap::calib::internal
