#include "opticap/core/euler.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>

namespace opticap::core {
namespace {

constexpr std::array<std::array<int, 3>, 6> kAxes = {{
    {0, 1, 2},  // XYZ
    {0, 2, 1},  // XZY
    {1, 0, 2},  // YXZ
    {1, 2, 0},  // YZX
    {2, 0, 1},  // ZXY
    {2, 1, 0},  // ZYX
}};

constexpr std::array<std::string_view, 6> kNames = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};

}  // namespace

std::string_view ToString(EulerOrder order) { return kNames[static_cast<int>(order)]; }

std::optional<EulerOrder> ParseEulerOrder(std::string_view text) {
  if (text.size() != 3) return std::nullopt;
  std::string upper(text);
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  for (int i = 0; i < 6; ++i) {
    if (kNames[i] == upper) return static_cast<EulerOrder>(i);
  }
  return std::nullopt;
}

int EulerAxis(EulerOrder order, int i) { return kAxes[static_cast<int>(order)][i]; }

Eigen::Quaterniond QuaternionFromEuler(EulerOrder order, const Eigen::Vector3d& angles_rad) {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (int i = 0; i < 3; ++i) {
    q = q * Eigen::Quaterniond(Eigen::AngleAxisd(angles_rad[i], Eigen::Vector3d::Unit(EulerAxis(order, i))));
  }
  return q;
}

Eigen::Vector3d EulerFromQuaternion(EulerOrder order, const Eigen::Quaterniond& rotation) {
  // R = R_a(α) R_b(β) R_c(γ) with (a, b, c) a permutation of the axes. With
  // sign s = +1 for an even permutation (XYZ, YZX, ZXY) and -1 otherwise:
  //   R(a, c) = s · sin β
  //   α = atan2(-s R(b, c), R(c, c)),  γ = atan2(-s R(a, b), R(a, a))
  const int a = EulerAxis(order, 0);
  const int b = EulerAxis(order, 1);
  const int c = EulerAxis(order, 2);
  const double s = ((b - a + 3) % 3 == 1) ? 1.0 : -1.0;
  const Eigen::Matrix3d r = rotation.normalized().toRotationMatrix();
  const double sin_beta = std::clamp(s * r(a, c), -1.0, 1.0);
  const double beta = std::asin(sin_beta);
  double alpha = 0.0;
  double gamma = 0.0;
  if (std::abs(sin_beta) < 1.0 - 1e-12) {
    alpha = std::atan2(-s * r(b, c), r(c, c));
    gamma = std::atan2(-s * r(a, b), r(a, a));
  } else {
    // Gimbal lock: only α ± γ is defined; put it all in α (γ = 0).
    // With γ = 0, R(b, b) = cos α and R(c, b) = s sin α.
    alpha = std::atan2(s * r(c, b), r(b, b));
  }
  return {alpha, beta, gamma};
}

}  // namespace opticap::core
