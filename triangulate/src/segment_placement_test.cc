// FitSegmentPlacement against the Kabsch algorithm by singular value
// decomposition (written out below as the reference), on random point sets:
// rotations, scales, noise from none to points unrelated to the reference,
// planar sets, mirrored sets that no proper rotation matches, and the sets
// it must refuse.

#include "opticap/triangulate/segment_placement.h"

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <gtest/gtest.h>

namespace opticap::triangulate {
namespace {

// The least-squares proper rotation and scale by SVD: covariance = U Σ Vᵀ,
// R = U diag(1, 1, det(U Vᵀ)) Vᵀ, scale = tr(Σ diag(1, 1, det(U Vᵀ))) / Σ|r|².
struct ReferenceFit {
  Eigen::Matrix3d world_from_reference;
  double scale;
};

ReferenceFit SvdFit(const std::vector<Eigen::Vector3d>& reference, const std::vector<Eigen::Vector3d>& observed) {
  Eigen::Vector3d reference_centroid = Eigen::Vector3d::Zero(), observed_centroid = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < reference.size(); ++i) {
    reference_centroid += reference[i];
    observed_centroid += observed[i];
  }
  reference_centroid /= static_cast<double>(reference.size());
  observed_centroid /= static_cast<double>(reference.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double reference_norm2 = 0.0;
  for (std::size_t i = 0; i < reference.size(); ++i) {
    covariance += (observed[i] - observed_centroid) * (reference[i] - reference_centroid).transpose();
    reference_norm2 += (reference[i] - reference_centroid).squaredNorm();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d correction = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) correction(2, 2) = -1.0;
  const Eigen::Vector3d values = svd.singularValues();
  return {svd.matrixU() * correction * svd.matrixV().transpose(),
          (values[0] + values[1] + correction(2, 2) * values[2]) / reference_norm2};
}

Eigen::Matrix3d RandomRotation(std::mt19937& random) {
  std::normal_distribution<double> normal;
  return Eigen::Quaterniond(normal(random), normal(random), normal(random), normal(random))
      .normalized()
      .toRotationMatrix();
}

Eigen::Vector3d RandomVector(std::mt19937& random, double sd) {
  std::normal_distribution<double> normal(0.0, sd);
  return Eigen::Vector3d(normal(random), normal(random), normal(random));
}

enum class Shape { kGeneral, kPlanar, kMirrored, kUnrelated };

// Compares one random case with the SVD's answer; returns false when the
// fit refused it.
bool CompareOnRandomCase(std::mt19937& random, Shape shape, bool estimate_scale) {
  const int count = std::uniform_int_distribution<int>(3, 12)(random);
  const double noise_sd = std::uniform_real_distribution<double>(0.0, 0.02)(random);
  const double true_scale = std::uniform_real_distribution<double>(0.5, 2.0)(random);
  const Eigen::Matrix3d rotation = RandomRotation(random);
  const Eigen::Vector3d offset = RandomVector(random, 2.0);
  const Eigen::Vector3d plane_normal = RandomVector(random, 1.0).normalized();
  std::vector<Eigen::Vector3d> reference, observed;
  for (int i = 0; i < count; ++i) {
    Eigen::Vector3d r = RandomVector(random, 0.1) + Eigen::Vector3d(0.3, -0.2, 1.0);
    if (shape == Shape::kPlanar) r -= plane_normal * plane_normal.dot(r);
    Eigen::Vector3d local = r;
    if (shape == Shape::kMirrored) local.x() = -local.x();
    Eigen::Vector3d o = offset + true_scale * (rotation * local) + RandomVector(random, noise_sd);
    if (shape == Shape::kUnrelated) o = RandomVector(random, 0.3);
    reference.push_back(r);
    observed.push_back(o);
  }
  const std::optional<SegmentPlacement> fit = FitSegmentPlacement(reference, observed, true_scale, estimate_scale);
  if (!fit) return false;
  const ReferenceFit expected = SvdFit(reference, observed);
  EXPECT_NEAR((fit->world_from_reference - expected.world_from_reference).norm(), 0.0, 1e-9);
  EXPECT_NEAR(fit->world_from_reference.determinant(), 1.0, 1e-12);
  const double scale = estimate_scale ? std::max(expected.scale, 1e-6) : true_scale;
  EXPECT_NEAR(fit->scale, scale, 1e-9 * scale);
  // The RMS the SVD's placement leaves.
  double sum2 = 0.0;
  const Eigen::Vector3d reference_centroid = fit->reference_centroid, observed_centroid = fit->observed_centroid;
  for (std::size_t i = 0; i < reference.size(); ++i) {
    const Eigen::Vector3d placed =
        observed_centroid + scale * (expected.world_from_reference * (reference[i] - reference_centroid));
    sum2 += (placed - observed[i]).squaredNorm();
  }
  EXPECT_NEAR(fit->rms_m, std::sqrt(sum2 / static_cast<double>(count)), 1e-9);
  return true;
}

TEST(FitSegmentPlacement, MatchesTheSvdOnRandomCases) {
  std::mt19937 random(11);
  for (const Shape shape : {Shape::kGeneral, Shape::kPlanar, Shape::kMirrored, Shape::kUnrelated}) {
    for (const bool estimate_scale : {false, true}) {
      int fitted = 0;
      for (int trial = 0; trial < 2000; ++trial) fitted += CompareOnRandomCase(random, shape, estimate_scale);
      // Random triangles are refused now and then as points on a line.
      EXPECT_GE(fitted, 1980) << "shape " << static_cast<int>(shape);
    }
  }
}

TEST(FitSegmentPlacement, RecoversAnExactRigidMotion) {
  std::mt19937 random(3);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Matrix3d rotation = RandomRotation(random);
    const Eigen::Vector3d offset = RandomVector(random, 1.0);
    std::vector<Eigen::Vector3d> reference, observed;
    for (int i = 0; i < 3 + trial % 4; ++i) {
      reference.push_back(RandomVector(random, 0.2));
      observed.push_back(offset + 1.3 * (rotation * reference.back()));
    }
    const std::optional<SegmentPlacement> fit = FitSegmentPlacement(reference, observed, 1.0, true);
    ASSERT_TRUE(fit);
    EXPECT_NEAR((fit->world_from_reference - rotation).norm(), 0.0, 1e-10);
    EXPECT_NEAR(fit->scale, 1.3, 1e-10);
    EXPECT_NEAR(fit->rms_m, 0.0, 1e-12);
    EXPECT_NEAR((fit->Place(reference[0]) - observed[0]).norm(), 0.0, 1e-12);
  }
}

// Two points carried into one place, and points already in place: the
// covariance has a repeated singular value or none at all.
TEST(FitSegmentPlacement, TurnsSymmetricAndCollapsedSetsProperly) {
  const std::vector<Eigen::Vector3d> square{{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  const std::optional<SegmentPlacement> same = FitSegmentPlacement(square, square, 1.0, false);
  ASSERT_TRUE(same);
  EXPECT_NEAR((same->world_from_reference - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);

  const std::vector<Eigen::Vector3d> point(4, Eigen::Vector3d(0.5, 0.5, 0.5));
  const std::optional<SegmentPlacement> collapsed = FitSegmentPlacement(square, point, 1.0, true);
  ASSERT_TRUE(collapsed);
  EXPECT_NEAR(collapsed->world_from_reference.determinant(), 1.0, 1e-12);
  EXPECT_NEAR(collapsed->scale, 1e-6, 1e-12);

  // A square seen mirrored: the best proper rotation is no better than many.
  std::vector<Eigen::Vector3d> mirrored = square;
  for (Eigen::Vector3d& p : mirrored) p.z() = 0.3 * p.x();
  std::vector<Eigen::Vector3d> flipped = mirrored;
  for (Eigen::Vector3d& p : flipped) p.x() = -p.x();
  const std::optional<SegmentPlacement> flip = FitSegmentPlacement(mirrored, flipped, 1.0, false);
  ASSERT_TRUE(flip);
  EXPECT_NEAR(flip->world_from_reference.determinant(), 1.0, 1e-12);
  EXPECT_NEAR((flip->world_from_reference * flip->world_from_reference.transpose() - Eigen::Matrix3d::Identity()).norm(),
              0.0, 1e-12);
}

TEST(FitSegmentPlacement, RefusesTooFewPointsPointsOnALineAndUnequalSizes) {
  const std::vector<Eigen::Vector3d> two{{0, 0, 0}, {1, 0, 0}};
  EXPECT_FALSE(FitSegmentPlacement(two, two, 1.0, false));
  const std::vector<Eigen::Vector3d> line{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  EXPECT_FALSE(FitSegmentPlacement(line, line, 1.0, true));
  const std::vector<Eigen::Vector3d> triangle{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_TRUE(FitSegmentPlacement(triangle, triangle, 1.0, false));
  EXPECT_FALSE(FitSegmentPlacement(triangle, line, 1.0, false));
}

}  // namespace
}  // namespace opticap::triangulate
