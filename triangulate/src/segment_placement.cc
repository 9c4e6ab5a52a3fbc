#include "segment_placement.h"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>

namespace opticap::triangulate {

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
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d r = reference[i] - placement.reference_centroid;
    const Eigen::Vector3d o = observed[i] - placement.observed_centroid;
    covariance += o * r.transpose();
    spread += r * r.transpose();
    reference_norm2 += r.squaredNorm();
  }
  // Points on a line leave the rotation about it open.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> spread_solver;
  spread_solver.computeDirect(spread, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d spread_values = spread_solver.eigenvalues();  // increasing
  if (!(spread_values[1] > 1e-4 * spread_values[2]) || spread_values[1] < 1e-8) return std::nullopt;

  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d correction = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) correction(2, 2) = -1.0;
  placement.world_from_reference = svd.matrixU() * correction * svd.matrixV().transpose();
  if (estimate_scale) {
    const Eigen::Vector3d values = svd.singularValues();
    const double trace = values[0] + values[1] + correction(2, 2) * values[2];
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
