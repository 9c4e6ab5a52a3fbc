#include "opticap/solve/joint_precision.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Dense>

#include "opticap/core/error.h"
#include "opticap/solve/skeleton_data.h"
#include "quaternion_tangent.h"

namespace opticap::solve {
namespace {

constexpr double kStep = 1e-6;  // radians or metres
// Singular values of the markers' Jacobian below this fraction of the
// largest count as zero, and a joint moving by more than kFreeMotion (m or
// rad per unit of a free direction) along them as not fixed.
constexpr double kNullSingularValue = 1e-7;
constexpr double kFreeMotion = 1e-6;

// `parameters` with tangent coordinate `coordinate` of `joint` moved by
// `step`: a quaternion block through the solver's own manifold.
void Step(const ModelJoint& joint, int coordinate, double step, std::vector<double>& parameters) {
  double* block = parameters.data() + joint.first_parameter;
  const bool root = joint.joint.type == core::JointType::kFreeRoot;
  if (root && coordinate < 3) {
    block[coordinate] += step;
    return;
  }
  if (root || joint.joint.type == core::JointType::kBall) {
    double* wxyz = root ? block + 3 : block;
    Eigen::Vector3d delta = Eigen::Vector3d::Zero();
    delta[root ? coordinate - 3 : coordinate] = step;
    const double before[4] = {wxyz[0], wxyz[1], wxyz[2], wxyz[3]};
    JointQuaternionManifold().Plus(before, delta.data(), wxyz);
    return;
  }
  block[coordinate] += step;  // a hinge's or universal joint's angle
}

// The rotation vector of a · b⁻¹.
Eigen::Vector3d RotationVector(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::AngleAxisd turn(a * b.conjugate());
  return turn.angle() * turn.axis();
}

// sqrt of the largest eigenvalue of a 3 × 3 covariance.
double WorstSigma(const Eigen::Matrix3d& covariance) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  return std::sqrt(std::max(0.0, solver.eigenvalues().maxCoeff()));
}

}  // namespace

std::vector<JointPrecision> JointPrecisionOf(const SkeletonModel& model, const std::vector<double>& parameters,
                                             const std::vector<std::uint8_t>& seen, double noise_m) {
  if (static_cast<int>(parameters.size()) != model.ParameterCount() ||
      static_cast<int>(seen.size()) != model.MarkerCount()) {
    throw core::Error("joint precision: " + std::to_string(parameters.size()) + " parameters and " +
                      std::to_string(seen.size()) + " markers for a model of " +
                      std::to_string(model.ParameterCount()) + " and " + std::to_string(model.MarkerCount()));
  }
  if (!(noise_m >= 0.0) || !std::isfinite(noise_m)) throw core::Error("joint precision: noise must be 0 or more");
  const int joint_count = model.JointCount();
  const int tangent_count = model.TangentCount();
  std::vector<int> seen_markers;
  for (int m = 0; m < model.MarkerCount(); ++m) {
    if (seen[m]) seen_markers.push_back(m);
  }
  Eigen::MatrixXd markers_jacobian(3 * seen_markers.size(), tangent_count);
  Eigen::MatrixXd positions_jacobian(3 * joint_count, tangent_count);
  Eigen::MatrixXd orientations_jacobian(3 * joint_count, tangent_count);
  SkeletonData plus(model), minus(model);
  int column = 0;
  for (const ModelJoint& joint : model.joints()) {
    for (int coordinate = 0; coordinate < joint.tangent_count; ++coordinate, ++column) {
      std::vector<double> stepped = parameters;
      Step(joint, coordinate, kStep, stepped);
      ForwardKinematics(model, stepped, plus);
      stepped = parameters;
      Step(joint, coordinate, -kStep, stepped);
      ForwardKinematics(model, stepped, minus);
      for (std::size_t k = 0; k < seen_markers.size(); ++k) {
        const int m = seen_markers[k];
        markers_jacobian.block<3, 1>(3 * k, column) =
            (plus.marker_in_world[m] - minus.marker_in_world[m]) / (2.0 * kStep);
      }
      for (int j = 0; j < joint_count; ++j) {
        positions_jacobian.block<3, 1>(3 * j, column) =
            (plus.joint_in_world[j] - minus.joint_in_world[j]) / (2.0 * kStep);
        orientations_jacobian.block<3, 1>(3 * j, column) =
            RotationVector(plus.world_from_joint[j], minus.world_from_joint[j]) / (2.0 * kStep);
      }
    }
  }
  // J = U S Vᵀ: the columns of V with a singular value below
  // kNullSingularValue of the largest are what the markers leave free.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(markers_jacobian, Eigen::ComputeThinV);
  const Eigen::VectorXd& singular = svd.singularValues();
  const double cutoff = kNullSingularValue * (singular.size() > 0 ? singular(0) : 0.0);
  int rank = 0;
  while (rank < singular.size() && singular(rank) > cutoff) ++rank;
  const Eigen::MatrixXd determined = svd.matrixV().leftCols(rank) * singular.head(rank).cwiseInverse().asDiagonal();
  const Eigen::MatrixXd free = svd.matrixV().rightCols(tangent_count - rank);
  const auto sigma = [&](const Eigen::MatrixXd& jacobian) {
    // A quantity the free directions move is not fixed at all.
    if (free.cols() > 0 && (jacobian * free).norm() > kFreeMotion) return std::numeric_limits<double>::infinity();
    const Eigen::MatrixXd spread = jacobian * determined;  // C = noise² · spread · spreadᵀ
    return noise_m * WorstSigma(spread * spread.transpose());
  };
  std::vector<JointPrecision> precision(joint_count);
  for (int j = 0; j < joint_count; ++j) {
    precision[j].position_sigma_m = sigma(positions_jacobian.middleRows(3 * j, 3));
    precision[j].orientation_sigma_rad = sigma(orientations_jacobian.middleRows(3 * j, 3));
  }
  return precision;
}

}  // namespace opticap::solve
