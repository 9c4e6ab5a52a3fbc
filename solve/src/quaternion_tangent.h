#pragma once
// The rotation blocks of a pose (a free root's, a ball joint's) are unit
// quaternions w, x, y, z. The optimiser moves them in their own frame:
//   q ⊞ δ = q ⊗ Exp(δ),  Exp(δ) = (cos(|δ|/2), sin(|δ|/2) · δ/|δ|)
// so that R(q ⊞ δ) = R(q) · Exp([δ]×): δ is a rotation vector in the
// joint's frame. At δ = 0, d(q ⊞ δ)/dδ = ½ B with B = [q ⊗ (0, e_x),
// q ⊗ (0, e_y), q ⊗ (0, e_z)], whose columns are orthonormal and normal to
// q. So a residual's Jacobian J_δ in the tangent becomes the ambient one
// J_q = J_δ · 2 Bᵀ (then J_q · ½ B = J_δ), which is also the true derivative
// with respect to q of a function of the normalised quaternion.

#include <ceres/manifold.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace opticap::solve {

// The normalised quaternion of a block w, x, y, z.
Eigen::Quaterniond QuaternionFromWxyz(const double* wxyz);

// 2 Bᵀ, row-major as a Ceres Jacobian block wants it.
Eigen::Matrix<double, 3, 4, Eigen::RowMajor> AmbientFromTangent(const double* wxyz);

class JointQuaternionManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 4; }
  int TangentSize() const override { return 3; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  // δ = Log(x⁻¹ ⊗ y), the rotation vector from x to y in x's frame.
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

}  // namespace opticap::solve
