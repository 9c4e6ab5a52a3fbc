#pragma once
// A point's path over a few frames as a polynomial in time, fitted by least
// squares to its samples. The tracker takes a track's motion at its last
// measurement from one; the gap filler the velocities at a gap's ends.

#include <span>

#include <Eigen/Core>

namespace opticap::triangulate {

// p(k) = Σ c_i kⁱ (column i of `coefficients`, i ≤ degree), k in the units
// of the offsets fitted (frames: metres per frame, per frame², …).
struct PolynomialFit {
  static constexpr int kMaxDegree = 3;
  int degree = 0;
  Eigen::Matrix<double, 3, kMaxDegree + 1> coefficients = Eigen::Matrix<double, 3, kMaxDegree + 1>::Zero();

  Eigen::Vector3d At(double k) const;
  Eigen::Vector3d Derivative(double k) const;
  Eigen::Vector3d SecondDerivative(double k) const;
};

// Least-squares fit of the given degree (0 to kMaxDegree) to the positions
// at the given offsets, by the normal equations (well conditioned for the
// few frames around 0 it serves). Needs more distinct offsets than
// `degree`; the caller ensures it. Allocates nothing.
PolynomialFit FitPolynomial(std::span<const double> offsets, std::span<const Eigen::Vector3d> positions, int degree);

}  // namespace opticap::triangulate
