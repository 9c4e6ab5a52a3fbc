#include "opticap/io/bvh_motion.h"

#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Geometry>

#include "opticap/core/error.h"
#include "opticap/core/forward_kinematics.h"

namespace opticap::io {
namespace {

constexpr double kRadiansPerDegree = std::numbers::pi / 180.0;

// World from file, for lengths.
Eigen::Matrix3d WorldFromFile(const BvhImportOptions& options) { return FileFromWorld(options.up_axis).transpose(); }

core::JointType TypeOf(const BvhJoint& joint, std::vector<int>& axes) {
  axes.clear();
  for (const BvhChannel channel : joint.channels) {
    if (!IsPosition(channel)) axes.push_back(ChannelAxis(channel));
  }
  if (joint.parent < 0) return core::JointType::kFreeRoot;
  if (joint.end_site || axes.empty()) return core::JointType::kFixed;
  if (axes.size() == 1) return core::JointType::kHinge;
  if (axes.size() == 2 && axes[0] != axes[1]) return core::JointType::kUniversal;
  return core::JointType::kBall;
}

}  // namespace

void BvhImportOptions::Check() const {
  if (!std::isfinite(metres_per_unit) || metres_per_unit <= 0.0) {
    throw core::Error("BVH import: metres per file unit must be a finite number > 0, not " +
                      std::to_string(metres_per_unit));
  }
}

core::Skeleton SkeletonFromBvh(const BvhFile& file, const BvhImportOptions& options) {
  options.Check();
  const Eigen::Matrix3d world_from_file = WorldFromFile(options);
  std::vector<core::Joint> joints;
  joints.reserve(file.joints.size());
  std::vector<int> axes;
  for (const BvhJoint& bvh_joint : file.joints) {
    core::Joint joint;
    joint.name = bvh_joint.name;
    joint.parent = bvh_joint.parent;
    joint.offset_in_parent = world_from_file * (bvh_joint.offset * options.metres_per_unit);
    joint.type = TypeOf(bvh_joint, axes);
    if (joint.type == core::JointType::kHinge || joint.type == core::JointType::kUniversal) {
      joint.axis_a = world_from_file * Eigen::Vector3d::Unit(axes[0]);
      if (joint.type == core::JointType::kUniversal) joint.axis_b = world_from_file * Eigen::Vector3d::Unit(axes[1]);
    }
    joints.push_back(std::move(joint));
  }
  return core::Skeleton(std::move(joints));
}

core::Pose PoseFromBvhFrame(const BvhFile& file, int frame, const BvhImportOptions& options) {
  options.Check();
  if (frame < 0 || frame >= file.frame_count) {
    throw core::Error("BVH frame " + std::to_string(frame) + " out of range (the file has " +
                      std::to_string(file.frame_count) + " frames)");
  }
  const Eigen::Matrix3d world_from_file = WorldFromFile(options);
  const Eigen::Quaterniond world_from_file_rotation(world_from_file);
  const std::span<const double> values = file.Frame(frame);
  core::Pose pose;
  pose.local_rotations.reserve(file.joints.size());
  pose.local_translations.reserve(file.joints.size());
  for (const BvhJoint& joint : file.joints) {
    Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
    Eigen::Vector3d translation = joint.offset;
    bool has_position = false;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    for (std::size_t c = 0; c < joint.channels.size(); ++c) {
      const BvhChannel channel = joint.channels[c];
      const double value = values[static_cast<std::size_t>(joint.first_channel) + c];
      if (IsPosition(channel)) {
        position[ChannelAxis(channel)] = value;
        has_position = true;
      } else {
        rotation *= Eigen::Quaterniond(
            Eigen::AngleAxisd(value * kRadiansPerDegree, Eigen::Vector3d::Unit(ChannelAxis(channel))));
      }
    }
    if (has_position) translation = position;
    rotation.normalize();
    if (options.up_axis != BvhUpAxis::kZ) {
      rotation = world_from_file_rotation * rotation * world_from_file_rotation.conjugate();
    }
    pose.local_rotations.push_back(rotation);
    pose.local_translations.push_back(world_from_file * (translation * options.metres_per_unit));
  }
  return pose;
}

BvhMotion MotionFromBvh(const BvhFile& file, const BvhImportOptions& options) {
  BvhMotion result;
  result.skeleton = SkeletonFromBvh(file, options);
  result.motion.rate_hz = 1.0 / file.frame_time_s;
  result.motion.frames.reserve(static_cast<std::size_t>(file.frame_count));
  for (int frame = 0; frame < file.frame_count; ++frame) {
    result.motion.frames.push_back(PoseFromBvhFrame(file, frame, options));
  }
  result.rotation_orders.reserve(file.joints.size());
  for (const BvhJoint& joint : file.joints) result.rotation_orders.push_back(BvhRotationOrder(joint));
  return result;
}

std::vector<Eigen::Vector3d> BvhJointPositions(const BvhFile& file, int frame) {
  const BvhImportOptions as_written = BvhImportOptions::AsWritten();
  const core::Skeleton skeleton = SkeletonFromBvh(file, as_written);
  return core::ForwardKinematics(skeleton, PoseFromBvhFrame(file, frame, as_written)).joint_in_world;
}

}  // namespace opticap::io
