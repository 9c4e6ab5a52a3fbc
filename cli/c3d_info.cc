// `opticap info` for a C3D file.

#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "info_command.h"
#include "opticap/io/c3d_reader.h"
#include "warnings.h"

namespace opticap::cli {
namespace {

struct MissingCounts {
  long long missing = 0;
  long long total = 0;
};

MissingCounts CountMissing(const io::C3dData& data) {
  MissingCounts counts;
  counts.total = static_cast<long long>(data.points.size());
  for (const io::C3dPointSample& sample : data.points) counts.missing += sample.valid ? 0 : 1;
  return counts;
}

std::string Join(const std::vector<std::string>& items, std::string_view separator) {
  std::string joined;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i) joined += separator;
    joined += items[i].empty() ? "\"\"" : items[i];
  }
  return joined;
}

}  // namespace

void PrintC3dInfo(const std::filesystem::path& path, bool json) {
  const io::C3dFile file = io::ReadC3d(path);
  for (const io::C3dWarning& warning : file.warnings) PrintWarning(path, warning.message);

  const io::C3dData& data = file.data;
  const MissingCounts missing = CountMissing(data);
  const std::vector<std::string> labels = file.PointLabels();
  const std::vector<std::string> analog_labels = file.AnalogLabels();
  const int first_frame = file.FirstFrame();
  const int last_frame = data.frame_count > 0 ? first_frame + data.frame_count - 1 : first_frame;

  if (json) {
    nlohmann::ordered_json out;
    out["file"] = path.string();
    out["format"] = "c3d";
    out["processor"] = std::string(io::ToString(file.processor));
    out["storage"] = std::string(io::ToString(file.storage));
    out["frames"] = data.frame_count;
    out["first_frame"] = first_frame;
    out["last_frame"] = last_frame;
    out["rate_hz"] = file.PointRateHz();
    out["points"] = data.point_count;
    out["units"] = file.PointUnits();
    out["labels"] = labels;
    out["analog_channels"] = data.analog_channel_count;
    out["analog_rate_hz"] = data.analog_channel_count > 0 ? nlohmann::ordered_json(file.AnalogRateHz()) : nullptr;
    out["analog_labels"] = analog_labels;
    nlohmann::ordered_json events = nlohmann::ordered_json::array();
    for (const io::C3dEvent& event : file.events) {
      events.push_back({{"label", event.label}, {"time_s", event.time_s}});
    }
    out["events"] = events;
    out["missing_samples"] = missing.missing;
    out["total_samples"] = missing.total;
    nlohmann::ordered_json warnings = nlohmann::ordered_json::array();
    for (const io::C3dWarning& warning : file.warnings) warnings.push_back(warning.message);
    out["warnings"] = warnings;
    std::cout << out.dump(2) << "\n";
    return;
  }

  std::printf("file:             %s\n", path.string().c_str());
  std::printf("format:           C3D\n");
  std::printf("processor:        %s\n", std::string(io::ToString(file.processor)).c_str());
  std::printf("storage:          %s\n", std::string(io::ToString(file.storage)).c_str());
  std::printf("frames:           %d (numbered %d to %d)\n", data.frame_count, first_frame, last_frame);
  std::printf("rate:             %g Hz\n", file.PointRateHz());
  std::printf("points:           %d\n", data.point_count);
  std::printf("units:            %s\n", file.PointUnits().c_str());
  std::printf("labels:           %s\n", Join(labels, " ").c_str());
  if (data.analog_channel_count > 0) {
    std::printf("analog channels:  %d at %g Hz\n", data.analog_channel_count, file.AnalogRateHz());
    std::printf("analog labels:    %s\n", Join(analog_labels, " ").c_str());
  } else {
    std::printf("analog channels:  0\n");
  }
  std::printf("events:           %zu\n", file.events.size());
  for (const io::C3dEvent& event : file.events) {
    std::printf("  %-16s %.4f s\n", event.label.c_str(), event.time_s);
  }
  const double percent = missing.total > 0 ? 100.0 * static_cast<double>(missing.missing) / static_cast<double>(missing.total) : 0.0;
  std::printf("missing samples:  %lld of %lld (%.2f %%)\n", missing.missing, missing.total, percent);
}

}  // namespace opticap::cli
