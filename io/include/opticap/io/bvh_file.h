#pragma once
// The content of a BVH file as the file states it: the joint hierarchy in
// file order (End Sites included), each joint's OFFSET and CHANNELS, and the
// MOTION section's raw channel values per frame. Values keep the file's own
// units (lengths as written, angles in degrees) and axes; conversion to
// opticap's skeleton and motion (metres, radians, Z up) is in bvh_motion.h.
//
// Layout of a BVH file:
//   HIERARCHY
//   ROOT <name>            one or more ROOT blocks
//   {
//     OFFSET x y z          offset from the parent, in the parent's frame
//     CHANNELS n <c1> … <cn>  any of X/Y/Z position and X/Y/Z rotation
//     JOINT <name> { … }    children, same layout as ROOT
//     End Site { OFFSET x y z }
//   }
//   MOTION
//   Frames: N
//   Frame Time: t          seconds per frame
//   N × (total channel count) numbers, each frame's values in the order the
//   channels appear in the hierarchy.

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "opticap/core/euler.h"

namespace opticap::io {

enum class BvhChannel { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };

std::string_view ToString(BvhChannel channel);  // "Xposition", ..., as files spell them
std::optional<BvhChannel> ParseBvhChannel(std::string_view text);  // case-insensitive
bool IsPosition(BvhChannel channel);
int ChannelAxis(BvhChannel channel);  // 0 = x, 1 = y, 2 = z

// A ROOT, JOINT or End Site block.
struct BvhJoint {
  // ROOT and JOINT: the name as written (the rest of the line, runs of blanks
  // reduced to one space). End Site: "<parent name>/EndSite", with a number
  // appended from the second End Site of the same parent on ("…/EndSite2").
  std::string name;
  int parent = -1;  // index into BvhFile::joints; -1 for a ROOT
  bool end_site = false;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // file units, in the parent's frame
  std::vector<BvhChannel> channels;                 // as listed; empty for an End Site
  int first_channel = 0;  // index of channels[0] among a frame's values
  int line = 0;           // line of the ROOT / JOINT / End keyword (1-based)
};

struct BvhFile {
  std::vector<BvhJoint> joints;  // file order: parents before children
  int channel_count = 0;         // values per frame, all joints together
  int frame_count = 0;
  double frame_time_s = 0.0;
  // frame_count × channel_count values, frame after frame, in file units
  // (degrees for rotations).
  std::vector<double> values;

  // A frame's values; frame in [0, frame_count).
  std::span<const double> Frame(int frame) const;
  // The value of joints[joint].channels[channel] in a frame (indices in range).
  double Value(int frame, int joint, int channel) const;
  int FindJoint(std::string_view name) const;  // -1 when absent
  std::vector<int> Roots() const;
};

// The rotation order of a joint whose rotation channels are exactly three
// distinct axes ("Zrotation Xrotation Yrotation" → kZXY, wherever the
// position channels sit); std::nullopt for any other set (End Sites, joints
// with fewer, more or repeated rotation channels).
std::optional<core::EulerOrder> BvhRotationOrder(const BvhJoint& joint);

// The joint's rotation channels as letters in listed order: "ZXY", "Z", ""
// (none), "XYZX" (unusual sets are shown as they are).
std::string BvhRotationChannelLetters(const BvhJoint& joint);

}  // namespace opticap::io
