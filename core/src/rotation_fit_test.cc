#include "opticap/core/rotation_fit.h"

#include <vector>

#include <gtest/gtest.h>

#include "opticap/core/error.h"

namespace opticap::core {
namespace {

TEST(RotationFit, RecoversARotationFromRotatedPoints) {
  const Eigen::Quaterniond truth(Eigen::AngleAxisd(2.5, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()));
  const std::vector<Eigen::Vector3d> from = {{0.1, 0.0, 0.0}, {0.0, 0.2, 0.05}, {-0.1, 0.05, 0.3}};
  std::vector<Eigen::Vector3d> to;
  for (const Eigen::Vector3d& p : from) to.push_back(truth * p);
  EXPECT_LT(RotationFit(from, to).angularDistance(truth), 1e-12);
}

TEST(RotationFit, IsAProperRotationEvenForAMirroredSet) {
  const std::vector<Eigen::Vector3d> from = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const std::vector<Eigen::Vector3d> to = {{1, 0, 0}, {0, 1, 0}, {0, 0, -1}};  // a reflection
  const Eigen::Matrix3d rotation = RotationFit(from, to).toRotationMatrix();
  EXPECT_NEAR(rotation.determinant(), 1.0, 1e-12);
  EXPECT_TRUE((rotation * rotation.transpose()).isIdentity(1e-12));
}

TEST(RotationFit, NeedsAsManyVectorsOnEachSide) {
  const std::vector<Eigen::Vector3d> two = {{1, 0, 0}, {0, 1, 0}};
  const std::vector<Eigen::Vector3d> one = {{1, 0, 0}};
  EXPECT_THROW(RotationFit(two, one), Error);
}

}  // namespace
}  // namespace opticap::core
