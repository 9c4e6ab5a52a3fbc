#pragma once
// A 3-vector that keeps its direction: x ⊞ δ = x + δ · x/|x|, δ one number,
// so that only its length moves. The subject calibration moves each bone's
// offset on it, its direction in the parent's frame being what no marker
// settles (the parent's frame could turn with it). Not for the zero vector.

#include <ceres/manifold.h>

namespace opticap::solve {

class RayManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 3; }
  int TangentSize() const override { return 1; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

}  // namespace opticap::solve
