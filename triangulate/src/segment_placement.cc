#include "opticap/triangulate/segment_placement.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>

namespace opticap::triangulate {
namespace {

// Determinant of `a` without row `row` and column `col`.
double MinorDeterminant(const Eigen::Matrix4d& a, int row, int col) {
  int rows[3], cols[3];
  for (int i = 0, r = 0, c = 0; i < 4; ++i) {
    if (i != row) rows[r++] = i;
    if (i != col) cols[c++] = i;
  }
  const auto m = [&](int i, int j) { return a(rows[i], cols[j]); };
  return m(0, 0) * (m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1)) - m(0, 1) * (m(1, 0) * m(2, 2) - m(1, 2) * m(2, 0)) +
         m(0, 2) * (m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0));
}

// The proper rotation R that maximises tr(Rᵀ · covariance) (covariance =
// Σ observed · referenceᵀ, centred), by Horn's closed form: R's unit
// quaternion is the eigenvector of the symmetric 4×4 matrix N below for its
// largest eigenvalue λ (= σ1 + σ2 ± σ3 of the covariance). λ is the largest
// root of N's characteristic polynomial λ⁴ + c2 λ² + c1 λ + c0, found by
// Newton's method from an upper bound (the polynomial is convex from there
// down to the root, so the steps fall monotonically onto it); the
// eigenvector is a column of the adjugate of N − λI, which has rank one.
// `upper_bound` ≥ σ1 + σ2 + σ3. nullopt when λ is (nearly) repeated, which
// leaves the eigenvector, and so the rotation, poorly determined.
std::optional<Eigen::Matrix3d> HornRotation(const Eigen::Matrix3d& covariance, double upper_bound) {
  // s(a, b) = Σ reference_a · observed_b.
  const auto s = [&](int a, int b) { return covariance(b, a); };
  Eigen::Matrix4d n;
  n << s(0, 0) + s(1, 1) + s(2, 2), s(1, 2) - s(2, 1), s(2, 0) - s(0, 2), s(0, 1) - s(1, 0),  //
      s(1, 2) - s(2, 1), s(0, 0) - s(1, 1) - s(2, 2), s(0, 1) + s(1, 0), s(2, 0) + s(0, 2),    //
      s(2, 0) - s(0, 2), s(0, 1) + s(1, 0), -s(0, 0) + s(1, 1) - s(2, 2), s(1, 2) + s(2, 1),   //
      s(0, 1) - s(1, 0), s(2, 0) + s(0, 2), s(1, 2) + s(2, 1), -s(0, 0) - s(1, 1) + s(2, 2);
  const double c2 = -2.0 * covariance.squaredNorm();
  const double c1 = -8.0 * covariance.determinant();
  const double c0 = n.determinant();
  double lambda = upper_bound;
  if (!(lambda > 0.0) || !std::isfinite(lambda)) return std::nullopt;
  for (int iteration = 0; iteration < 100; ++iteration) {
    const double lambda2 = lambda * lambda;
    const double p = ((lambda2 + c2) * lambda + c1) * lambda + c0;
    const double dp = (4.0 * lambda2 + 2.0 * c2) * lambda + c1;
    if (!(dp > 0.0)) break;
    const double step = p / dp;
    if (!(step > 1e-15 * lambda)) break;  // on the root, to rounding
    lambda -= step;
  }
  Eigen::Vector4d q;  // w, x, y, z
  for (int pass = 0; pass < 2; ++pass) {
    const Eigen::Matrix4d a = n - lambda * Eigen::Matrix4d::Identity();
    // adj(a) = k · q qᵀ: its largest diagonal entry marks its best column.
    int column = 0;
    double largest = 0.0;
    for (int i = 0; i < 4; ++i) {
      const double diagonal = std::abs(MinorDeterminant(a, i, i));
      if (diagonal > largest) {
        largest = diagonal;
        column = i;
      }
    }
    // |adj(a)| is the product of λ's gaps to the other three eigenvalues.
    if (!(largest > 1e-6 * lambda * lambda * lambda)) return std::nullopt;
    for (int j = 0; j < 4; ++j) q[j] = ((column + j) % 2 == 0 ? 1.0 : -1.0) * MinorDeterminant(a, column, j);
    q.normalize();
    // The root of the polynomial is as good as its coefficients; the
    // Rayleigh quotient of the eigenvector found is better, and the
    // eigenvector from it better again.
    lambda = q.dot(n * q);
  }
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
}

// The same rotation from the covariance's singular value decomposition (the
// Kabsch algorithm), for the cases Horn's form leaves open.
Eigen::Matrix3d SvdRotation(const Eigen::Matrix3d& covariance) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d correction = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) correction(2, 2) = -1.0;
  return svd.matrixU() * correction * svd.matrixV().transpose();
}

}  // namespace

std::optional<SegmentPlacement> FitSegmentPlacement(std::span<const Eigen::Vector3d> reference,
                                                    std::span<const Eigen::Vector3d> observed, double scale,
                                                    bool estimate_scale) {
  const std::size_t count = reference.size();
  if (count < 3 || observed.size() != count) return std::nullopt;
  SegmentPlacement placement;
  for (std::size_t i = 0; i < count; ++i) {
    placement.reference_centroid += reference[i];
    placement.observed_centroid += observed[i];
  }
  placement.reference_centroid /= static_cast<double>(count);
  placement.observed_centroid /= static_cast<double>(count);

  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // Σ observed · referenceᵀ
  Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();
  double reference_norm2 = 0.0;
  double observed_norm2 = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d r = reference[i] - placement.reference_centroid;
    const Eigen::Vector3d o = observed[i] - placement.observed_centroid;
    covariance += o * r.transpose();
    spread += r * r.transpose();
    reference_norm2 += r.squaredNorm();
    observed_norm2 += o.squaredNorm();
  }
  // Points on a line leave the rotation about it open.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> spread_solver;
  spread_solver.computeDirect(spread, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d spread_values = spread_solver.eigenvalues();  // increasing
  if (!(spread_values[1] > 1e-4 * spread_values[2]) || spread_values[1] < 1e-8) return std::nullopt;

  // σ1 + σ2 + σ3 ≤ √(Σ|r|² Σ|o|²) (Cauchy–Schwarz) and ≤ √3 ‖covariance‖.
  const double upper_bound =
      std::min(std::sqrt(reference_norm2 * observed_norm2), std::sqrt(3.0 * covariance.squaredNorm()));
  const std::optional<Eigen::Matrix3d> horn = HornRotation(covariance, upper_bound);
  placement.world_from_reference = horn ? *horn : SvdRotation(covariance);
  if (estimate_scale) {
    // tr(Rᵀ · covariance) = σ1 + σ2 ± σ3, the scaled fit's Σ o · R r.
    const double trace = placement.world_from_reference.cwiseProduct(covariance).sum();
    placement.scale = reference_norm2 > 0.0 ? std::max(trace / reference_norm2, 1e-6) : 1.0;
  } else {
    placement.scale = scale;
  }
  double sum2 = 0.0;
  for (std::size_t i = 0; i < count; ++i) sum2 += (placement.Place(reference[i]) - observed[i]).squaredNorm();
  placement.rms_m = std::sqrt(sum2 / static_cast<double>(count));
  return placement;
}

}  // namespace opticap::triangulate
