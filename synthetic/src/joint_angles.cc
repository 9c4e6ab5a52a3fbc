#include "opticap/synthetic/joint_angles.h"

#include <cmath>
#include <numbers>
#include <string>

#include "opticap/core/error.h"
#include "opticap/core/euler.h"

namespace opticap::synthetic {
namespace {

Eigen::Vector3d UnitAxis(const core::Joint& joint, const Eigen::Vector3d& axis, const char* which) {
  const double norm = axis.norm();
  if (!(norm > 1e-12) || !std::isfinite(norm)) {
    throw core::Error("joint '" + joint.name + "': " + which + " is not a usable axis");
  }
  return axis / norm;
}

// Columns: axis_a, axis_b made orthogonal to it, and their cross product.
// In that frame a universal joint's rotation is Rx(α) · Ry(β).
Eigen::Matrix3d UniversalFrame(const core::Joint& joint) {
  const Eigen::Vector3d a = UnitAxis(joint, joint.axis_a, "axis_a");
  const Eigen::Vector3d b_raw = UnitAxis(joint, joint.axis_b, "axis_b");
  Eigen::Vector3d b = b_raw - b_raw.dot(a) * a;
  if (b.norm() < 1e-6) throw core::Error("joint '" + joint.name + "': axis_a and axis_b are parallel");
  b.normalize();
  Eigen::Matrix3d frame;
  frame.col(0) = a;
  frame.col(1) = b;
  frame.col(2) = a.cross(b);
  return frame;
}

double WrapAngle(double angle) {
  constexpr double kPi = std::numbers::pi;
  angle = std::remainder(angle, 2.0 * kPi);
  if (angle <= -kPi) angle += 2.0 * kPi;
  return angle;
}

}  // namespace

int JointAngleCount(core::JointType type) {
  switch (type) {
    case core::JointType::kFreeRoot:
    case core::JointType::kBall: return 3;
    case core::JointType::kUniversal: return 2;
    case core::JointType::kHinge: return 1;
    case core::JointType::kFixed: return 0;
  }
  return 0;
}

Eigen::Vector3d JointAnglesFromRotation(const core::Joint& joint, const Eigen::Quaterniond& local_rotation) {
  const Eigen::Quaterniond q = local_rotation.normalized();
  switch (joint.type) {
    case core::JointType::kFreeRoot:
    case core::JointType::kBall: return core::EulerFromQuaternion(joint.limits.order, q);
    case core::JointType::kHinge: {
      // Twist about the axis of a swing-twist decomposition.
      const Eigen::Vector3d axis = UnitAxis(joint, joint.axis_a, "axis_a");
      return {WrapAngle(2.0 * std::atan2(q.vec().dot(axis), q.w())), 0.0, 0.0};
    }
    case core::JointType::kUniversal: {
      const Eigen::Matrix3d frame = UniversalFrame(joint);
      const Eigen::Matrix3d in_frame = frame.transpose() * q.toRotationMatrix() * frame;
      const Eigen::Vector3d xyz = core::EulerFromQuaternion(core::EulerOrder::kXYZ, Eigen::Quaterniond(in_frame));
      return {xyz[0], xyz[1], 0.0};
    }
    case core::JointType::kFixed: return Eigen::Vector3d::Zero();
  }
  return Eigen::Vector3d::Zero();
}

Eigen::Quaterniond RotationFromJointAngles(const core::Joint& joint, const Eigen::Vector3d& angles_rad) {
  switch (joint.type) {
    case core::JointType::kFreeRoot:
    case core::JointType::kBall: return core::QuaternionFromEuler(joint.limits.order, angles_rad);
    case core::JointType::kHinge:
      return Eigen::Quaterniond(Eigen::AngleAxisd(angles_rad[0], UnitAxis(joint, joint.axis_a, "axis_a")));
    case core::JointType::kUniversal: {
      const Eigen::Matrix3d frame = UniversalFrame(joint);
      return Eigen::Quaterniond(Eigen::AngleAxisd(angles_rad[0], frame.col(0))) *
             Eigen::Quaterniond(Eigen::AngleAxisd(angles_rad[1], frame.col(1)));
    }
    case core::JointType::kFixed: return Eigen::Quaterniond::Identity();
  }
  return Eigen::Quaterniond::Identity();
}

double JointTypeResidual(const core::Joint& joint, const Eigen::Quaterniond& local_rotation) {
  const Eigen::Quaterniond nearest = RotationFromJointAngles(joint, JointAnglesFromRotation(joint, local_rotation));
  return nearest.angularDistance(local_rotation.normalized());
}

bool WithinJointLimits(const core::Joint& joint, const Eigen::Vector3d& angles_rad, double tolerance_rad) {
  if (!joint.limits.enabled) return true;
  const int count = JointAngleCount(joint.type);
  for (int i = 0; i < count; ++i) {
    if (angles_rad[i] < joint.limits.min_rad[i] - tolerance_rad) return false;
    if (angles_rad[i] > joint.limits.max_rad[i] + tolerance_rad) return false;
  }
  return true;
}

}  // namespace opticap::synthetic
