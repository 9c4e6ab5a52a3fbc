#pragma once
// A BvhFile in opticap's vocabulary: a core::Skeleton and a core::Motion.
//
// Joint i of the skeleton is BvhFile::joints[i] (End Sites included, as
// kFixed joints named "<Parent>/EndSite"). Per joint and frame:
//   - the local rotation is the product of the joint's rotation channels in
//     the order they are listed ("Zrotation Xrotation Yrotation" gives
//     Rz·Rx·Ry, each about the joint's own axes), angles in degrees;
//   - the local translation is the OFFSET, unless the joint has position
//     channels: then the channel values replace the OFFSET (as Blender's
//     importer reads them; a component without a channel is 0). For a root
//     this makes the position channels its world position, the root OFFSET
//     being ignored then.
// Lengths are scaled by metres_per_unit and, for a file that is Y up,
// rotated into opticap's Z-up world (bvh_up_axis.h): offsets and
// translations by W = FileFromWorld(kY)ᵀ, rotations by W·R·Wᵀ, so that every
// world joint position is W times the position in the file's axes.
//
// Joint types: a ROOT is kFreeRoot. Any other joint by its rotation
// channels: none → kFixed, one → kHinge (axis_a), two distinct → kUniversal
// (axis_a, axis_b), otherwise kBall. End Sites are kFixed. Position channels
// on a non-root joint do not change its type (the motion carries them).

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "opticap/core/euler.h"
#include "opticap/core/motion.h"
#include "opticap/core/skeleton.h"
#include "opticap/io/bvh_file.h"
#include "opticap/io/bvh_up_axis.h"

namespace opticap::io {

struct BvhImportOptions {
  double metres_per_unit = 0.01;      // file units to metres: 0.01 for cm, 0.0254 for inches
  BvhUpAxis up_axis = BvhUpAxis::kY;  // the file's up axis, turned into opticap's Z up

  // The file's own units and axes, unchanged (scale 1, no rotation).
  static BvhImportOptions AsWritten() { return {1.0, BvhUpAxis::kZ}; }

  void Check() const;  // throws core::Error unless metres_per_unit is finite and > 0
};

struct BvhMotion {
  core::Skeleton skeleton;
  core::Motion motion;  // rate_hz = 1 / frame time
  // Per skeleton joint, the file's rotation order where the joint has
  // exactly three distinct rotation channels (BvhRotationOrder), so that a
  // writer can keep it (BvhWriteOptions::joint_rotation_orders).
  std::vector<std::optional<core::EulerOrder>> rotation_orders;
};

// Throws core::Error when a scaled offset is not finite.
core::Skeleton SkeletonFromBvh(const BvhFile& file, const BvhImportOptions& options);

// One frame's local rotations and translations. Throws core::Error when
// `frame` is out of range.
core::Pose PoseFromBvhFrame(const BvhFile& file, int frame, const BvhImportOptions& options);

BvhMotion MotionFromBvh(const BvhFile& file, const BvhImportOptions& options);

// World position of every joint (End Sites included) in one frame, in the
// file's own units and axes, by core::ForwardKinematics.
std::vector<Eigen::Vector3d> BvhJointPositions(const BvhFile& file, int frame);

}  // namespace opticap::io
