#include "polynomial_fit.h"

#include <Eigen/Cholesky>

namespace opticap::triangulate {

Eigen::Vector3d PolynomialFit::At(double k) const {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = degree; i >= 0; --i) p = p * k + coefficients.col(i);
  return p;
}

Eigen::Vector3d PolynomialFit::Derivative(double k) const {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (int i = degree; i >= 1; --i) v = v * k + i * coefficients.col(i);
  return v;
}

Eigen::Vector3d PolynomialFit::SecondDerivative(double k) const {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  for (int i = degree; i >= 2; --i) a = a * k + (i * (i - 1)) * coefficients.col(i);
  return a;
}

PolynomialFit FitPolynomial(std::span<const double> offsets, std::span<const Eigen::Vector3d> positions, int degree) {
  // Normal equations at the full size, the unused terms pinned to zero by a
  // unit diagonal, so that the solve has fixed size.
  constexpr int kTerms = PolynomialFit::kMaxDegree + 1;
  const int terms = degree + 1;
  Eigen::Matrix<double, kTerms, kTerms> normal = Eigen::Matrix<double, kTerms, kTerms>::Zero();
  Eigen::Matrix<double, kTerms, 3> right = Eigen::Matrix<double, kTerms, 3>::Zero();
  Eigen::Matrix<double, kTerms, 1> basis = Eigen::Matrix<double, kTerms, 1>::Zero();
  for (std::size_t row = 0; row < positions.size(); ++row) {
    double power = 1.0;
    for (int term = 0; term < terms; ++term, power *= offsets[row]) basis(term) = power;
    normal.noalias() += basis * basis.transpose();
    right.noalias() += basis * positions[row].transpose();
  }
  for (int term = terms; term < kTerms; ++term) normal(term, term) = 1.0;
  PolynomialFit fit;
  fit.degree = degree;
  fit.coefficients = normal.ldlt().solve(right).transpose();
  return fit;
}

}  // namespace opticap::triangulate
