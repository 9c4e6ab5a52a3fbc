#include "opticap/core/rotation_fit.h"

#include <Eigen/SVD>

#include "opticap/core/error.h"

namespace opticap::core {

Eigen::Quaterniond RotationFit(std::span<const Eigen::Vector3d> from, std::span<const Eigen::Vector3d> to) {
  if (from.size() != to.size()) throw Error("rotation fit: as many vectors to carry as to carry them onto");
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) covariance += to[i] * from[i].transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d fix = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) fix(2, 2) = -1.0;
  return Eigen::Quaterniond(svd.matrixU() * fix * svd.matrixV().transpose()).normalized();
}

}  // namespace opticap::core
