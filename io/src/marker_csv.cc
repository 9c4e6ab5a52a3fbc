#include "opticap/io/marker_csv.h"

#include <string>
#include <vector>

#include "csv_text.h"
#include "opticap/core/error.h"
#include "opticap/io/atomic_file.h"
#include "opticap/io/c3d_trajectories.h"

namespace opticap::io {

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
      AppendNumber(line, sample.x);
      line += ',';
      AppendNumber(line, sample.y);
      line += ',';
      AppendNumber(line, sample.z);
      line += ',';
      if (sample.residual >= 0.0f) AppendNumber(line, sample.residual);
      line += '\n';
      stream << line;
    }
  }
}

void WriteMarkerCsv(const C3dFile& file, const std::filesystem::path& path) {
  WriteFileAtomically(path, [&](std::ostream& stream) { WriteMarkerCsv(file, stream); });
}

}  // namespace opticap::io
