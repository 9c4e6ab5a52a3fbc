#include "opticap/io/marker_csv.h"

#include <array>
#include <charconv>
#include <string>
#include <string_view>
#include <vector>

#include "opticap/core/error.h"
#include "opticap/io/atomic_file.h"
#include "opticap/io/c3d_trajectories.h"

namespace opticap::io {
namespace {

// The shortest text that reads back to the same float.
void AppendFloat(std::string& line, float value) {
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  line.append(buffer.data(), result.ptr);
}

std::string CsvField(std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(text);
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"') quoted.push_back('"');
    quoted.push_back(c);
  }
  quoted.push_back('"');
  return quoted;
}

}  // namespace

void WriteMarkerCsv(const C3dFile& file, std::ostream& stream) {
  const C3dData& data = file.data;
  if (data.points.size() != static_cast<std::size_t>(data.frame_count) *
                                static_cast<std::size_t>(data.point_count)) {
    throw core::Error("C3D data holds " + std::to_string(data.points.size()) +
                      " point samples, not frames x points");
  }
  std::vector<std::string> names;
  for (const std::string& name : UniqueC3dPointNames(file)) names.push_back(CsvField(name));

  stream << "frame,name,x,y,z,residual\n";
  std::string line;
  for (int frame = 0; frame < data.frame_count; ++frame) {
    for (int point = 0; point < data.point_count; ++point) {
      const C3dPointSample& sample = data.Point(frame, point);
      if (!sample.valid) continue;
      line = std::to_string(frame);
      line += ',';
      line += names[static_cast<std::size_t>(point)];
      line += ',';
      AppendFloat(line, sample.x);
      line += ',';
      AppendFloat(line, sample.y);
      line += ',';
      AppendFloat(line, sample.z);
      line += ',';
      if (sample.residual >= 0.0f) AppendFloat(line, sample.residual);
      line += '\n';
      stream << line;
    }
  }
}

void WriteMarkerCsv(const C3dFile& file, const std::filesystem::path& path) {
  WriteFileAtomically(path, [&](std::ostream& stream) { WriteMarkerCsv(file, stream); });
}

}  // namespace opticap::io
