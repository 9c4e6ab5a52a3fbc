#pragma once
// Smooth scalar curves the procedural motions are built from.

#include <algorithm>
#include <cmath>
#include <numbers>

namespace opticap::synthetic {

// One degree in radians, for the angles the motions are written in.
inline constexpr double kDeg = std::numbers::pi / 180.0;

// 0 at u ≤ 0, 1 at u ≥ 1, zero slope at both ends.
inline double Smoothstep(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * (3.0 - 2.0 * u);
}

inline double Lerp(double a, double b, double w) { return a + (b - a) * w; }

// x − floor(x), in [0, 1).
inline double Fraction(double x) { return x - std::floor(x); }

// The cubic from (0, p0) with slope v0 to (duration, p1) with slope v1,
// evaluated at t (clamped to [0, duration]).
inline double Hermite(double p0, double v0, double p1, double v1, double duration, double t) {
  const double u = std::clamp(t / duration, 0.0, 1.0);
  const double u2 = u * u;
  const double u3 = u2 * u;
  return (2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * duration * v0 + (-2 * u3 + 3 * u2) * p1 +
         (u3 - u2) * duration * v1;
}

// Over u in [0, 1]: from 0 to `first`, on to `second`, back to 0, each leg
// eased in and out (a quarter, a half and a quarter of the time).
inline double SwingThrough(double u, double first, double second) {
  if (u <= 0.25) return first * Smoothstep(u / 0.25);
  if (u <= 0.75) return Lerp(first, second, Smoothstep((u - 0.25) / 0.5));
  return second * (1.0 - Smoothstep((u - 0.75) / 0.25));
}

// Over u in [0, 1]: from 0 to `peak` and back, eased.
inline double GoAndReturn(double u, double peak) {
  return u <= 0.5 ? peak * Smoothstep(u / 0.5) : peak * (1.0 - Smoothstep((u - 0.5) / 0.5));
}

}  // namespace opticap::synthetic
