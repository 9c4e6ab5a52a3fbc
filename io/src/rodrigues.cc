#include "rodrigues.h"

#include <cmath>

namespace opticap::io {

Eigen::Quaterniond QuaternionFromRodrigues(const Eigen::Vector3d& rodrigues) {
  const double angle = rodrigues.norm();
  // sin(angle / 2) / angle, by its series below 1e-4 rad where the quotient
  // loses digits (the next term, angle⁴ / 3840, is below 1e-19 there).
  const double half_sine_over_angle =
      angle < 1e-4 ? 0.5 - angle * angle / 48.0 : std::sin(0.5 * angle) / angle;
  const Eigen::Vector3d xyz = half_sine_over_angle * rodrigues;
  return Eigen::Quaterniond(std::cos(0.5 * angle), xyz.x(), xyz.y(), xyz.z());
}

Eigen::Vector3d RodriguesFromQuaternion(const Eigen::Quaterniond& rotation) {
  // q and -q are the same rotation; the one with w >= 0 has angle <= π.
  const double sign = rotation.w() < 0.0 ? -1.0 : 1.0;
  const double w = sign * rotation.w();
  const Eigen::Vector3d xyz = sign * rotation.vec();
  const double sine_half = xyz.norm();
  // angle = 2 atan2(|xyz|, w) is accurate for every angle; angle / sin(angle
  // / 2) tends to 2 / w as the angle goes to 0.
  const double angle = 2.0 * std::atan2(sine_half, w);
  const double scale = sine_half < 1e-8 ? 2.0 / w : angle / sine_half;
  return scale * xyz;
}

}  // namespace opticap::io
