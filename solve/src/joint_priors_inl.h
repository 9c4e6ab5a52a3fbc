#pragma once
// Template definitions for joint_priors.h.

#include <ceres/rotation.h>

namespace opticap::solve {

template <typename T>
void EulerAnglesOfQuaternion(core::EulerOrder order, const T* wxyz, T* angles) {
  T rotation[9];  // row-major
  ceres::QuaternionToRotation(wxyz, rotation);
  const auto r = [&rotation](int row, int column) { return rotation[3 * row + column]; };
  const int i = core::EulerAxis(order, 0);
  const int j = core::EulerAxis(order, 1);
  const int k = core::EulerAxis(order, 2);
  // (i, j, k) a cyclic order of (x, y, z): sign +1; otherwise -1.
  const double sign = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
  T sine = sign * r(i, k);
  if (sine > T(1.0)) sine = T(1.0);
  if (sine < T(-1.0)) sine = T(-1.0);
  using std::asin;
  using std::atan2;
  angles[1] = asin(sine);
  angles[0] = atan2(-sign * r(j, k), r(k, k));
  angles[2] = atan2(-sign * r(i, j), r(i, i));
}

}  // namespace opticap::solve
