#include "quaternion_tangent.h"

#include <cmath>

namespace opticap::solve {
namespace {

// B = [q ⊗ (0, e_x), q ⊗ (0, e_y), q ⊗ (0, e_z)], rows w, x, y, z.
Eigen::Matrix<double, 4, 3> TangentBasis(const Eigen::Quaterniond& q) {
  Eigen::Matrix<double, 4, 3> basis;
  for (int i = 0; i < 3; ++i) {
    Eigen::Quaterniond axis(0.0, 0.0, 0.0, 0.0);
    axis.vec()[i] = 1.0;
    const Eigen::Quaterniond column = q * axis;
    basis.col(i) << column.w(), column.x(), column.y(), column.z();
  }
  return basis;
}

void StoreWxyz(const Eigen::Quaterniond& q, double* wxyz) {
  wxyz[0] = q.w();
  wxyz[1] = q.x();
  wxyz[2] = q.y();
  wxyz[3] = q.z();
}

}  // namespace

Eigen::Quaterniond QuaternionFromWxyz(const double* wxyz) {
  return Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]).normalized();
}

Eigen::Matrix<double, 3, 4, Eigen::RowMajor> AmbientFromTangent(const double* wxyz) {
  return 2.0 * TangentBasis(QuaternionFromWxyz(wxyz)).transpose();
}

bool JointQuaternionManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  const Eigen::Vector3d rotation_vector(delta[0], delta[1], delta[2]);
  const double angle = rotation_vector.norm();
  Eigen::Quaterniond step = Eigen::Quaterniond::Identity();
  if (angle > 0.0) step = Eigen::Quaterniond(Eigen::AngleAxisd(angle, rotation_vector / angle));
  StoreWxyz((QuaternionFromWxyz(x) * step).normalized(), x_plus_delta);
  return true;
}

bool JointQuaternionManifold::PlusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 4, 3, Eigen::RowMajor>>{jacobian} = 0.5 * TangentBasis(QuaternionFromWxyz(x));
  return true;
}

bool JointQuaternionManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  Eigen::Quaterniond difference = QuaternionFromWxyz(x).conjugate() * QuaternionFromWxyz(y);
  if (difference.w() < 0.0) difference.coeffs() = -difference.coeffs();
  const Eigen::AngleAxisd angle_axis(difference);
  Eigen::Map<Eigen::Vector3d>{y_minus_x} = angle_axis.angle() * angle_axis.axis();
  return true;
}

bool JointQuaternionManifold::MinusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 3, 4, Eigen::RowMajor>>{jacobian} = AmbientFromTangent(x);
  return true;
}

}  // namespace opticap::solve
