#include "opticap/io/bvh_joint_csv.h"

#include <string>
#include <vector>

#include "csv_text.h"
#include "opticap/core/forward_kinematics.h"
#include "opticap/io/atomic_file.h"
#include "opticap/io/bvh_motion.h"

namespace opticap::io {

void WriteBvhJointPositionsCsv(const BvhFile& file, std::ostream& stream) {
  const BvhImportOptions as_written = BvhImportOptions::AsWritten();
  const core::Skeleton skeleton = SkeletonFromBvh(file, as_written);
  std::vector<std::string> names;
  names.reserve(file.joints.size());
  for (const BvhJoint& joint : file.joints) names.push_back(CsvField(joint.name));

  stream << "frame,joint,x,y,z\n";
  core::WorldPose world;
  std::string line;
  for (int frame = 0; frame < file.frame_count; ++frame) {
    core::ForwardKinematics(skeleton, PoseFromBvhFrame(file, frame, as_written), world);
    const std::string frame_text = std::to_string(frame);
    for (std::size_t j = 0; j < names.size(); ++j) {
      line = frame_text;
      line.push_back(',');
      line += names[j];
      for (int i = 0; i < 3; ++i) {
        line.push_back(',');
        // + 0.0 writes a negative zero as "0".
        AppendNumber(line, world.joint_in_world[j][i] + 0.0);
      }
      line.push_back('\n');
      stream.write(line.data(), static_cast<std::streamsize>(line.size()));
    }
  }
}

void WriteBvhJointPositionsCsv(const BvhFile& file, const std::filesystem::path& out) {
  WriteFileAtomically(out, [&](std::ostream& stream) { WriteBvhJointPositionsCsv(file, stream); });
}

}  // namespace opticap::io
