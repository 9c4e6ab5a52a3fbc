// core::Camera's projection against OpenCV's: for the same intrinsics,
// distortion and pose, Camera::ProjectToPixel and cv::projectPoints give the
// same pixels to 1e-9 px, for the 5- and 8-coefficient models with
// tangential terms, on seeded cameras and points across the whole image.

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "opticap/core/camera.h"
#include "opticap/synthetic/rig_generator.h"
#include "opticap/synthetic/seeded_random.h"

namespace opticap::tests {
namespace {

constexpr double kTolerancePx = 1e-9;

// World points whose pixels cover the image of `reference`: a grid over the
// normalised coordinates (x/z, y/z) the image spans from corner to corner
// (its corners cast back through `reference`'s lens), each point at a depth
// between 1 and 12 m in front of `camera`. Building the grid in undistorted
// coordinates keeps every point on the physical side of the lens model
// (the rational model folds back far outside the image, where inverting it
// would pick points that no lens would see).
std::vector<Eigen::Vector3d> PointsAcrossTheImage(const core::Camera& reference, const core::Camera& camera,
                                                  synthetic::SeededRandom& random, int steps) {
  Eigen::Vector2d low(0.0, 0.0), high(0.0, 0.0);
  const double w = reference.image_size.width_px, h = reference.image_size.height_px;
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(w - 0.5, -0.5),
                                       Eigen::Vector2d(-0.5, h - 0.5), Eigen::Vector2d(w - 0.5, h - 0.5)}) {
    const Eigen::Vector3d ray = reference.RayInCamera(corner);
    low = low.cwiseMin(ray.head<2>());
    high = high.cwiseMax(ray.head<2>());
  }
  std::vector<Eigen::Vector3d> points;
  const core::Rigid3 world_from_cam = camera.cam_from_world.Inverse();
  for (int i = 0; i < steps; ++i) {
    for (int j = 0; j < steps; ++j) {
      const double x = low.x() + (high.x() - low.x()) * i / (steps - 1.0);
      const double y = low.y() + (high.y() - low.y()) * j / (steps - 1.0);
      points.push_back(world_from_cam * (random.Uniform(1.0, 12.0) * Eigen::Vector3d(x, y, 1.0)));
    }
  }
  return points;
}

struct Comparison {
  double worst_px = 0.0;
  int points = 0;
};

Comparison CompareWithOpenCv(const core::Camera& camera, const std::vector<Eigen::Vector3d>& points_in_world) {
  // Pose as cv::Rodrigues gives it from the rotation matrix.
  const Eigen::Matrix3d rotation = camera.cam_from_world.RotationMatrix();
  cv::Mat rotation_matrix(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) rotation_matrix.at<double>(r, c) = rotation(r, c);
  }
  cv::Mat rvec;
  cv::Rodrigues(rotation_matrix, rvec);
  const Eigen::Vector3d& t = camera.cam_from_world.translation;
  const cv::Mat tvec = (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z());
  const core::Intrinsics& k = camera.intrinsics;
  const cv::Mat camera_matrix = (cv::Mat_<double>(3, 3) << k.fx_px, 0.0, k.cx_px, 0.0, k.fy_px, k.cy_px, 0.0, 0.0, 1.0);
  const auto all = camera.distortion.Coefficients();
  const int count = camera.distortion.CoefficientCount();
  cv::Mat distortion(1, count, CV_64F);
  for (int i = 0; i < count; ++i) distortion.at<double>(0, i) = all[static_cast<std::size_t>(i)];

  std::vector<cv::Point3d> object_points;
  for (const Eigen::Vector3d& p : points_in_world) object_points.emplace_back(p.x(), p.y(), p.z());
  std::vector<cv::Point2d> image_points;
  cv::projectPoints(object_points, rvec, tvec, camera_matrix, distortion, image_points);

  // The same pose, as cv::Rodrigues's vector turns back into a matrix, so
  // the comparison is of the projection alone.
  cv::Mat rotation_back;
  cv::Rodrigues(rvec, rotation_back);
  core::Camera same_pose = camera;
  Eigen::Matrix3d rotation_used;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) rotation_used(r, c) = rotation_back.at<double>(r, c);
  }
  same_pose.cam_from_world.rotation = Eigen::Quaterniond(rotation_used);

  Comparison comparison;
  for (std::size_t i = 0; i < points_in_world.size(); ++i) {
    const auto ours = same_pose.ProjectToPixel(points_in_world[i]);
    EXPECT_TRUE(ours.has_value());
    if (!ours) continue;
    const double difference =
        std::max(std::abs(ours->x() - image_points[i].x), std::abs(ours->y() - image_points[i].y));
    comparison.worst_px = std::max(comparison.worst_px, difference);
    ++comparison.points;
  }
  return comparison;
}

// Rational-model coefficients on top of a generated camera's: with a
// denominator (k4..k6), the 8-coefficient model.
void MakeRational(core::Camera& camera, synthetic::SeededRandom& random) {
  camera.distortion.k1 = random.Uniform(0.2, 0.6);
  camera.distortion.k2 = random.Uniform(-0.1, 0.1);
  camera.distortion.k3 = random.Uniform(-0.01, 0.01);
  camera.distortion.k4 = random.Uniform(0.3, 0.7);
  camera.distortion.k5 = random.Uniform(-0.05, 0.05);
  camera.distortion.k6 = random.Uniform(-0.01, 0.01);
  camera.distortion.p1 = random.Uniform(-1e-3, 1e-3);
  camera.distortion.p2 = random.Uniform(-1e-3, 1e-3);
}

TEST(ProjectionOpenCv, FiveCoefficientModelAgreesWithProjectPoints) {
  double worst = 0.0;
  int points = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const core::Rig rig = synthetic::GenerateRig(synthetic::RigOptions(), seed);
    synthetic::SeededRandom random(seed + 100);
    for (const core::Camera& camera : rig.cameras) {
      ASSERT_EQ(camera.distortion.CoefficientCount(), 5);
      ASSERT_NE(camera.distortion.p1, 0.0);
      const Comparison comparison = CompareWithOpenCv(camera, PointsAcrossTheImage(camera, camera, random, 41));
      EXPECT_LT(comparison.worst_px, kTolerancePx) << camera.name << ", seed " << seed;
      worst = std::max(worst, comparison.worst_px);
      points += comparison.points;
    }
  }
  EXPECT_GE(points, 4 * 8 * 41 * 41);
  RecordProperty("worst_px", ::testing::PrintToString(worst));
}

TEST(ProjectionOpenCv, EightCoefficientModelAgreesWithProjectPoints) {
  double worst = 0.0;
  for (std::uint64_t seed = 11; seed <= 13; ++seed) {
    core::Rig rig = synthetic::GenerateRig(synthetic::RigOptions(), seed);
    synthetic::SeededRandom random(seed + 200);
    for (core::Camera& camera : rig.cameras) {
      const core::Camera reference = camera;
      MakeRational(camera, random);
      ASSERT_EQ(camera.distortion.CoefficientCount(), 8);
      const Comparison comparison = CompareWithOpenCv(camera, PointsAcrossTheImage(reference, camera, random, 41));
      EXPECT_LT(comparison.worst_px, kTolerancePx) << camera.name << ", seed " << seed;
      worst = std::max(worst, comparison.worst_px);
    }
  }
  RecordProperty("worst_px", ::testing::PrintToString(worst));
}

TEST(ProjectionOpenCv, AgreesOffCentreAndWithoutDistortion) {
  // Points well outside the image too (OpenCV's model has no bounds), and a
  // camera with no distortion at all.
  synthetic::RigOptions options;
  options.distortion = false;
  const core::Rig rig = synthetic::GenerateRig(options, 21);
  synthetic::SeededRandom random(5);
  for (const core::Camera& camera : rig.cameras) {
    std::vector<Eigen::Vector3d> points;
    const core::Rigid3 world_from_cam = camera.cam_from_world.Inverse();
    for (int i = 0; i < 500; ++i) {
      const Eigen::Vector3d p_in_cam(random.Uniform(-1.5, 1.5), random.Uniform(-1.2, 1.2), 1.0);
      points.push_back(world_from_cam * (random.Uniform(0.5, 10.0) * p_in_cam));
    }
    const Comparison comparison = CompareWithOpenCv(camera, points);
    EXPECT_LT(comparison.worst_px, kTolerancePx) << camera.name;
    EXPECT_EQ(comparison.points, 500);
  }
}

}  // namespace
}  // namespace opticap::tests
