#include "opticap/io/bvh_joint_csv.h"

#include <charconv>
#include <string>
#include <string_view>
#include <vector>

#include "opticap/core/forward_kinematics.h"
#include "opticap/io/atomic_file.h"
#include "opticap/io/bvh_motion.h"

namespace opticap::io {
namespace {

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted.push_back('"');
    quoted.push_back(c);
  }
  quoted.push_back('"');
  return quoted;
}

void AppendNumber(std::string& line, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value + 0.0);
  line.append(buffer, result.ptr);
}

}  // namespace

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
        AppendNumber(line, world.joint_in_world[j][i]);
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
