#include "joint_priors.h"

#include <cmath>

#include <ceres/autodiff_cost_function.h>

namespace opticap::solve {
namespace {

// 2 vec(a⁻¹ ⊗ b) with the sign of the shorter way round, for unit
// quaternions w, x, y, z.
template <typename T>
void QuaternionDifference(const double* a, const T* b, T* out) {
  const T w = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
  const T x = a[0] * b[1] - a[1] * b[0] - a[2] * b[3] + a[3] * b[2];
  const T y = a[0] * b[2] + a[1] * b[3] - a[2] * b[0] - a[3] * b[1];
  const T z = a[0] * b[3] - a[1] * b[2] + a[2] * b[1] - a[3] * b[0];
  const double sign = w < T(0.0) ? -2.0 : 2.0;
  out[0] = sign * x;
  out[1] = sign * y;
  out[2] = sign * z;
}

struct QuaternionPrior {
  const PoseSolverInput& input;
  int first_parameter;
  PriorWeights weights;

  template <typename T>
  bool operator()(const T* q, T* residuals) const {
    // The block is kept unit by its manifold; divide anyway, so that the
    // residual is a function of the rotation alone.
    using std::sqrt;
    const T norm = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    const T unit[4] = {q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm};
    QuaternionDifference(input.previous_parameters.data() + first_parameter, unit, residuals);
    const double smoothness = weights.smoothness_m_per_rad * input.smoothness_weight;
    for (int i = 0; i < 3; ++i) residuals[i] *= smoothness;
    const double identity[4] = {1.0, 0.0, 0.0, 0.0};
    QuaternionDifference(identity, unit, residuals + 3);
    for (int i = 3; i < 6; ++i) residuals[i] *= weights.rest_m_per_rad;
    return true;
  }
};

template <int kAngles>
struct AnglePrior {
  const PoseSolverInput& input;
  int first_parameter;
  PriorWeights weights;

  template <typename T>
  bool operator()(const T* angles, T* residuals) const {
    const double smoothness = weights.smoothness_m_per_rad * input.smoothness_weight;
    for (int i = 0; i < kAngles; ++i) {
      residuals[i] = smoothness * (angles[i] - input.previous_parameters[first_parameter + i]);
      residuals[kAngles + i] = weights.rest_m_per_rad * angles[i];
    }
    return true;
  }
};

struct TranslationPrior {
  const PoseSolverInput& input;
  int first_parameter;
  double weight_m_per_m;

  template <typename T>
  bool operator()(const T* translation, T* residuals) const {
    const double weight = weight_m_per_m * input.smoothness_weight;
    for (int i = 0; i < 3; ++i) {
      residuals[i] = weight * (translation[i] - input.previous_parameters[first_parameter + i]);
    }
    return true;
  }
};

// w · (angle − limit) beyond a limit, 0 within.
template <typename T>
T BeyondLimit(const T& angle, double min_rad, double max_rad, double weight) {
  if (angle < T(min_rad)) return weight * (angle - min_rad);
  if (angle > T(max_rad)) return weight * (angle - max_rad);
  return T(0.0);
}

struct BallLimit {
  core::JointLimits limits;
  double weight;

  template <typename T>
  bool operator()(const T* q, T* residuals) const {
    T angles[3];
    EulerAnglesOfQuaternion(limits.order, q, angles);
    for (int i = 0; i < 3; ++i) residuals[i] = BeyondLimit(angles[i], limits.min_rad[i], limits.max_rad[i], weight);
    return true;
  }
};

template <int kAngles>
struct AngleLimit {
  core::JointLimits limits;
  double weight;

  template <typename T>
  bool operator()(const T* angles, T* residuals) const {
    for (int i = 0; i < kAngles; ++i) {
      residuals[i] = BeyondLimit(angles[i], limits.min_rad[i], limits.max_rad[i], weight);
    }
    return true;
  }
};

}  // namespace

ceres::CostFunction* MakeRotationPrior(const ModelJoint& joint, const PoseSolverInput& input,
                                       const PriorWeights& weights) {
  switch (joint.joint.type) {
    case core::JointType::kFreeRoot:
      return new ceres::AutoDiffCostFunction<QuaternionPrior, 6, 4>(
          new QuaternionPrior{input, joint.first_parameter + 3, weights});
    case core::JointType::kBall:
      return new ceres::AutoDiffCostFunction<QuaternionPrior, 6, 4>(
          new QuaternionPrior{input, joint.first_parameter, weights});
    case core::JointType::kUniversal:
      return new ceres::AutoDiffCostFunction<AnglePrior<2>, 4, 2>(
          new AnglePrior<2>{input, joint.first_parameter, weights});
    case core::JointType::kHinge:
      return new ceres::AutoDiffCostFunction<AnglePrior<1>, 2, 1>(
          new AnglePrior<1>{input, joint.first_parameter, weights});
    case core::JointType::kFixed:
      break;
  }
  return nullptr;
}

ceres::CostFunction* MakeTranslationPrior(const ModelJoint& root, const PoseSolverInput& input,
                                          const PriorWeights& weights) {
  return new ceres::AutoDiffCostFunction<TranslationPrior, 3, 3>(
      new TranslationPrior{input, root.first_parameter, weights.smoothness_m_per_m});
}

ceres::CostFunction* MakeLimitCost(const ModelJoint& joint, const PriorWeights& weights) {
  const core::JointLimits& limits = joint.joint.limits;
  if (!limits.enabled) return nullptr;
  switch (joint.joint.type) {
    case core::JointType::kBall:
      return new ceres::AutoDiffCostFunction<BallLimit, 3, 4>(new BallLimit{limits, weights.limit_m_per_rad});
    case core::JointType::kUniversal:
      return new ceres::AutoDiffCostFunction<AngleLimit<2>, 2, 2>(new AngleLimit<2>{limits, weights.limit_m_per_rad});
    case core::JointType::kHinge:
      return new ceres::AutoDiffCostFunction<AngleLimit<1>, 1, 1>(new AngleLimit<1>{limits, weights.limit_m_per_rad});
    default:
      break;
  }
  return nullptr;
}

}  // namespace opticap::solve
