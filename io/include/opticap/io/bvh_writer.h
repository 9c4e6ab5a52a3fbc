#pragma once
// Writing a core::Skeleton and core::Motion as a BVH file.
//
// Layout (one keyword per line, "{" and "}" on lines of their own, since
// some importers are line-based; one frame per line):
//   HIERARCHY
//   ROOT <name>
//   {
//   	OFFSET x y z
//   	CHANNELS 6 Xposition Yposition Zposition <3 rotations>
//   	JOINT <name> { OFFSET …  CHANNELS 3 <rotations> (or 6) … }
//   	End Site { OFFSET x y z }
//   }
//   MOTION
//   Frames: N
//   Frame Time: 1 / rate_hz
//   <values of frame 0>
//   …
//
// - Joints are written depth first from each root in skeleton order; a
//   frame's values follow that order.
// - A leaf joint of type kFixed named as opticap's reader names End Sites
//   ("<Parent>/EndSite", then "<Parent>/EndSite2", … in child order) becomes
//   an End Site; its motion is ignored, a fixed joint being fixed. Every
//   other joint is a JOINT with three rotation channels, so every joint name
//   survives a round trip.
// - A root gets position channels holding its full position; its OFFSET is
//   the skeleton's reference position of the root (importers that read
//   position channels, Blender's and opticap's, ignore a root OFFSET then).
//   A non-root joint gets position channels (before its rotations) when its
//   motion translation differs from its skeleton offset in some frame, or on
//   every joint with BvhPositionChannels::kEveryJoint; they hold the full
//   local translation, replacing the OFFSET.
// - Lengths are multiplied by file_units_per_metre; with BvhUpAxis::kY the
//   whole skeleton and motion are rotated from opticap's Z-up world into Y
//   up (x_bvh = x, y_bvh = z, z_bvh = -y; bvh_up_axis.h). BVH has no comment
//   syntax, so the file cannot state its units or axes.
// - Angles are Euler angles in degrees from core::EulerFromQuaternion: the
//   middle angle in [-90°, 90°], the others in (-180°, 180°].
// - Numbers are shortest round-trip decimal (std::to_chars), so reading the
//   file back gives the very same doubles, unless significant_digits is set.

#include <filesystem>
#include <optional>
#include <ostream>
#include <vector>

#include "opticap/core/euler.h"
#include "opticap/core/motion.h"
#include "opticap/core/skeleton.h"
#include "opticap/io/bvh_up_axis.h"

namespace opticap::io {

enum class BvhPositionChannels {
  kWhereMoving,  // roots, and joints whose translation leaves their offset
  kEveryJoint,   // every JOINT (as some motion capture exports do)
};

struct BvhWriteOptions {
  core::EulerOrder rotation_order = core::EulerOrder::kZXY;
  // Empty, or one entry per skeleton joint: where set, that joint's order
  // instead of rotation_order (BvhMotion::rotation_orders keeps a file's).
  std::vector<std::optional<core::EulerOrder>> joint_rotation_orders;
  double file_units_per_metre = 100.0;  // centimetres; see ParseBvhUnits (bvh_units.h)
  BvhUpAxis up_axis = BvhUpAxis::kY;
  BvhPositionChannels position_channels = BvhPositionChannels::kWhereMoving;
  int significant_digits = 0;  // 0: shortest round trip; else 1 to 17 (as %.Ng)

  void Check() const;  // throws core::Error
};

// Throws core::Error when the options are invalid, the motion does not fit
// the skeleton (pose sizes), its rate is not finite and > 0, a value is not
// finite, or a joint name cannot be written (empty, leading/trailing or
// repeated blanks, line breaks, control characters, braces).
void WriteBvh(std::ostream& stream, const core::Skeleton& skeleton, const core::Motion& motion,
              const BvhWriteOptions& options = {});

// The same into a file, atomically (atomic_file.h): on any failure the file
// at `path` is left as it was. I/O failures are core::FileError.
void WriteBvh(const std::filesystem::path& path, const core::Skeleton& skeleton, const core::Motion& motion,
              const BvhWriteOptions& options = {});

}  // namespace opticap::io
