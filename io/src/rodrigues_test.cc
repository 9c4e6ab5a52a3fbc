#include "rodrigues.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

namespace opticap::io {
namespace {

Eigen::Matrix3d OpenCvMatrixFromRodrigues(const Eigen::Vector3d& rodrigues) {
  const cv::Mat vector = (cv::Mat_<double>(3, 1) << rodrigues.x(), rodrigues.y(), rodrigues.z());
  cv::Mat matrix;
  cv::Rodrigues(vector, matrix);
  Eigen::Matrix3d result;
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) result(row, col) = matrix.at<double>(row, col);
  }
  return result;
}

Eigen::Vector3d OpenCvRodriguesFromMatrix(const Eigen::Matrix3d& rotation) {
  cv::Mat matrix(3, 3, CV_64F);
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) matrix.at<double>(row, col) = rotation(row, col);
  }
  cv::Mat vector;
  cv::Rodrigues(matrix, vector);
  return {vector.at<double>(0), vector.at<double>(1), vector.at<double>(2)};
}

// Angles from 0 to just short of π about random axes, a few exact ones, and
// the tiny angles where the series takes over.
std::vector<Eigen::Vector3d> TestVectors() {
  std::mt19937_64 engine(99);
  const auto uniform = [&](double low, double high) {
    return low + (high - low) * (static_cast<double>(engine() >> 11) * 0x1.0p-53);
  };
  std::vector<Eigen::Vector3d> vectors = {Eigen::Vector3d::Zero(), {1e-12, 0, 0}, {0, -3e-7, 2e-7},
                                          {5e-5, 5e-5, -5e-5}, {0, 0, 1e-4}, {0, 0, 1.0001e-4},
                                          {M_PI / 2, 0, 0}, {0, -M_PI / 2, 0}, {1.0, 2.0, 2.0}};
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d axis = Eigen::Vector3d(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)).normalized();
    const double angle = i < 200 ? std::pow(10.0, uniform(-9, -2)) : uniform(0.0, M_PI - 1e-3);
    vectors.push_back(angle * axis);
  }
  return vectors;
}

TEST(Rodrigues, VectorToRotationAgreesWithOpenCv) {
  double worst = 0.0;
  for (const Eigen::Vector3d& rodrigues : TestVectors()) {
    const Eigen::Quaterniond rotation = QuaternionFromRodrigues(rodrigues);
    EXPECT_NEAR(rotation.norm(), 1.0, 1e-15);
    const double difference =
        (rotation.toRotationMatrix() - OpenCvMatrixFromRodrigues(rodrigues)).cwiseAbs().maxCoeff();
    worst = std::max(worst, difference);
    EXPECT_LT(difference, 1e-12) << rodrigues.transpose();
  }
  RecordProperty("worst_matrix_difference", ::testing::PrintToString(worst));
}

TEST(Rodrigues, RotationToVectorAgreesWithOpenCv) {
  double worst = 0.0;
  for (const Eigen::Vector3d& rodrigues : TestVectors()) {
    const Eigen::Quaterniond rotation = QuaternionFromRodrigues(rodrigues);
    const Eigen::Vector3d ours = RodriguesFromQuaternion(rotation);
    const Eigen::Vector3d opencv = OpenCvRodriguesFromMatrix(rotation.toRotationMatrix());
    EXPECT_LT((ours - rodrigues).cwiseAbs().maxCoeff(), 1e-12) << rodrigues.transpose();
    // cv::Rodrigues takes angles below ~1e-5 rad to be zero and loses digits
    // below ~1e-3 rad (it works from the matrix's entries); compare above.
    if (rodrigues.norm() < 1e-3) continue;
    worst = std::max(worst, (ours - opencv).cwiseAbs().maxCoeff());
    EXPECT_LT((ours - opencv).cwiseAbs().maxCoeff(), 1e-12) << rodrigues.transpose();
  }
  RecordProperty("worst_vector_difference", ::testing::PrintToString(worst));
}

TEST(Rodrigues, EitherSignOfTheQuaternionAndHalfTurns) {
  const Eigen::Quaterniond rotation(Eigen::AngleAxisd(2.0, Eigen::Vector3d(0.0, 0.6, 0.8)));
  const Eigen::Quaterniond negated(-rotation.w(), -rotation.x(), -rotation.y(), -rotation.z());
  EXPECT_LT((RodriguesFromQuaternion(rotation) - RodriguesFromQuaternion(negated)).norm(), 1e-15);
  EXPECT_LT((RodriguesFromQuaternion(rotation) - Eigen::Vector3d(0.0, 1.2, 1.6)).norm(), 1e-15);
  // A half turn: angle π, either direction of the axis is the same rotation.
  const Eigen::Vector3d half_turn = RodriguesFromQuaternion(Eigen::Quaterniond(0.0, 1.0, 0.0, 0.0));
  EXPECT_NEAR(half_turn.norm(), M_PI, 1e-15);
  EXPECT_LT((QuaternionFromRodrigues(half_turn).toRotationMatrix() - OpenCvMatrixFromRodrigues(half_turn))
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
  EXPECT_EQ(RodriguesFromQuaternion(Eigen::Quaterniond::Identity()), Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace opticap::io
