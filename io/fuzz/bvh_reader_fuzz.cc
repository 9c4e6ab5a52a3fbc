// libFuzzer target for the BVH reader. Any input must either read or throw
// core::Error; what reads must hold the reader's invariants, convert to a
// skeleton and motion, and (when it converts and writes) read back.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string_view>

#include "fuzz_require.h"
#include "opticap/core/error.h"
#include "opticap/core/forward_kinematics.h"
#include "opticap/io/bvh_motion.h"
#include "opticap/io/bvh_reader.h"
#include "opticap/io/bvh_summary.h"
#include "opticap/io/bvh_writer.h"

namespace {

using namespace opticap;
using fuzz::Require;

void CheckInvariants(const io::BvhFile& file) {
  Require(!file.joints.empty());
  Require(file.frame_count >= 0 && file.channel_count >= 0);
  Require(std::isfinite(file.frame_time_s) && file.frame_time_s > 0.0);
  Require(file.values.size() ==
          static_cast<std::size_t>(file.frame_count) * static_cast<std::size_t>(file.channel_count));
  int channels = 0;
  for (std::size_t j = 0; j < file.joints.size(); ++j) {
    const io::BvhJoint& joint = file.joints[j];
    Require(joint.parent >= -1 && joint.parent < static_cast<int>(j));
    Require(!joint.end_site || (joint.parent >= 0 && joint.channels.empty()));
    Require(joint.offset.allFinite());
    if (!joint.channels.empty()) Require(joint.first_channel == channels);
    channels += static_cast<int>(joint.channels.size());
  }
  Require(channels == file.channel_count);
  for (const double value : file.values) Require(std::isfinite(value));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  io::BvhFile file;
  try {
    file = io::ReadBvhFromString(text, "fuzz.bvh");
  } catch (const core::Error&) {
    return 0;
  }
  CheckInvariants(file);
  io::SummarizeBvh(file);

  // Conversion, forward kinematics and writing, on inputs of bounded work.
  if (file.joints.size() * static_cast<std::size_t>(file.frame_count + 1) > 50000) return 0;
  io::BvhMotion motion;
  try {
    motion = io::MotionFromBvh(file, io::BvhImportOptions::AsWritten());
  } catch (const core::Error&) {
    return 0;  // e.g. offsets that are not finite once scaled
  }
  for (const core::Pose& pose : motion.motion.frames) core::ForwardKinematics(motion.skeleton, pose);

  io::BvhWriteOptions options;
  options.joint_rotation_orders = motion.rotation_orders;
  options.file_units_per_metre = 1.0;
  options.up_axis = io::BvhUpAxis::kZ;
  std::ostringstream stream;
  try {
    io::WriteBvh(stream, motion.skeleton, motion.motion, options);
  } catch (const core::Error&) {
    return 0;  // names a BVH file cannot hold, a rate that overflows
  }
  // What the writer writes, the reader reads.
  const io::BvhFile again = io::ReadBvhFromString(stream.str(), "rewritten.bvh");
  CheckInvariants(again);
  Require(again.joints.size() == file.joints.size());
  Require(again.frame_count == file.frame_count);
  for (std::size_t j = 0; j < file.joints.size(); ++j) Require(again.joints[j].name == file.joints[j].name);
  return 0;
}
