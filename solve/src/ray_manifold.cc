#include "ray_manifold.h"

#include <cmath>

namespace opticap::solve {
namespace {

double Length(const double* x) { return std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]); }

}  // namespace

bool RayManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  const double length = Length(x);
  if (!(length > 0.0)) return false;
  for (int i = 0; i < 3; ++i) x_plus_delta[i] = x[i] + delta[0] * x[i] / length;
  return true;
}

bool RayManifold::PlusJacobian(const double* x, double* jacobian) const {
  const double length = Length(x);
  if (!(length > 0.0)) return false;
  for (int i = 0; i < 3; ++i) jacobian[i] = x[i] / length;  // 3 × 1
  return true;
}

bool RayManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  const double length = Length(x);
  if (!(length > 0.0)) return false;
  y_minus_x[0] = 0.0;
  for (int i = 0; i < 3; ++i) y_minus_x[0] += (y[i] - x[i]) * x[i] / length;
  return true;
}

bool RayManifold::MinusJacobian(const double* x, double* jacobian) const {
  return PlusJacobian(x, jacobian);  // 1 × 3, the same numbers
}

}  // namespace opticap::solve
