#include "opticap/io/trc_writer.h"

#include <cmath>
#include <string>
#include <vector>

#include "csv_text.h"
#include "opticap/core/error.h"
#include "opticap/io/atomic_file.h"
#include "opticap/io/c3d_trajectories.h"

namespace opticap::io {
namespace {

// The shortest text that reads back to the same number (AppendNumber).
std::string NumberText(double value) {
  std::string text;
  AppendNumber(text, value);
  return text;
}

std::string TrcName(std::string name) {
  for (char& c : name) {
    if (c == '\t' || c == '\r' || c == '\n') c = ' ';
  }
  return name;
}

std::string TrcUnits(const C3dFile& file) {
  const std::string units = file.PointUnits();
  try {
    return CanonicalC3dUnit(units);
  } catch (const core::Error&) {
    return TrcName(units);
  }
}

}  // namespace

void WriteTrc(const C3dFile& file, std::ostream& stream, std::string_view file_name) {
  const C3dData& data = file.data;
  if (data.points.size() != static_cast<std::size_t>(data.frame_count) *
                                static_cast<std::size_t>(data.point_count)) {
    throw core::Error("C3D data holds " + std::to_string(data.points.size()) +
                      " point samples, not frames x points");
  }
  const double rate_hz = file.PointRateHz();
  if (!(std::isfinite(rate_hz) && rate_hz > 0.0)) {
    throw core::Error("TRC needs a positive point rate; the C3D file gives " +
                      NumberText(rate_hz) + " Hz");
  }
  const std::string rate = NumberText(rate_hz);
  const std::string frames = std::to_string(data.frame_count);

  stream << "PathFileType\t4\t(X/Y/Z)\t" << TrcName(std::string(file_name)) << '\n';
  stream << "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
            "OrigDataStartFrame\tOrigNumFrames\n";
  stream << rate << '\t' << rate << '\t' << frames << '\t' << data.point_count << '\t'
         << TrcUnits(file) << '\t' << rate << '\t' << file.FirstFrame() << '\t' << frames << '\n';

  stream << "Frame#\tTime\t";
  for (const std::string& name : UniqueC3dPointNames(file)) stream << TrcName(name) << "\t\t\t";
  stream << "\n\t\t";
  for (int point = 1; point <= data.point_count; ++point) {
    stream << 'X' << point << "\tY" << point << "\tZ" << point << '\t';
  }
  stream << "\n\n";

  std::string line;
  for (int frame = 0; frame < data.frame_count; ++frame) {
    line = std::to_string(frame + 1);
    line += '\t';
    AppendNumber(line, static_cast<double>(frame) / rate_hz);
    line += '\t';
    for (int point = 0; point < data.point_count; ++point) {
      const C3dPointSample& sample = data.Point(frame, point);
      if (!sample.valid) {
        line += "\t\t\t";
        continue;
      }
      AppendNumber(line, sample.x);
      line += '\t';
      AppendNumber(line, sample.y);
      line += '\t';
      AppendNumber(line, sample.z);
      line += '\t';
    }
    line += '\n';
    stream << line;
  }
}

void WriteTrc(const C3dFile& file, const std::filesystem::path& path) {
  const std::string file_name = path.filename().string();
  WriteFileAtomically(path, [&](std::ostream& stream) { WriteTrc(file, stream, file_name); });
}

}  // namespace opticap::io
