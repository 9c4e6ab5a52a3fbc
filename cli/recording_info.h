#pragma once
// What `opticap info` shows alike of frame recordings (.ocfr) and
// observation recordings (.ocob): the record counts and, per camera, its
// image size, frame rate, frames and frame range. The printers add what is
// their format's own.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "opticap/core/camera.h"

namespace opticap::cli {

struct RecordingCameraInfo {
  std::string name;
  core::ImageSize image_size;
  double frame_rate_hz = 0.0;
  std::int64_t frames = 0;  // records, dropped ones included
  std::int64_t dropped = 0;
  std::int64_t first_frame_index = -1;
  std::int64_t last_frame_index = -1;
};

struct RecordingInfo {
  std::filesystem::path path;
  std::string_view kind;  // "frame recording"; "frame_recording" in JSON
  int version = 0;
  std::int64_t records = 0;
  std::vector<RecordingCameraInfo> cameras;

  std::int64_t Dropped() const;  // over all cameras
};

// From an io::...RecordingSummary (header.cameras, cameras, records).
template <class Summary>
RecordingInfo MakeRecordingInfo(const std::filesystem::path& path, std::string_view kind, int version,
                                const Summary& summary) {
  RecordingInfo info{path, kind, version, summary.records, {}};
  for (std::size_t i = 0; i < summary.cameras.size(); ++i) {
    const auto& camera = summary.header.cameras[i];
    const auto& counts = summary.cameras[i];
    info.cameras.push_back({camera.name, camera.image_size, camera.frame_rate_hz, counts.frames, counts.dropped,
                            counts.first_frame_index, counts.last_frame_index});
  }
  return info;
}

// file, format, version, camera_count, records, dropped.
nlohmann::ordered_json RecordingJson(const RecordingInfo& info);
// name, width_px, height_px, the fields of `after_size`, frame_rate_hz,
// frames, dropped, the fields of `after_dropped`, first_frame, last_frame.
nlohmann::ordered_json RecordingCameraJson(const RecordingCameraInfo& camera,
                                           const nlohmann::ordered_json& after_size,
                                           const nlohmann::ordered_json& after_dropped);

// The file, format and cameras lines, and the records as `records_label`
// ("frames:") with the dropped ones.
void PrintRecordingHead(const RecordingInfo& info, std::string_view records_label);
// "  <name> <w> x <h><layout>, <rate>, <n> frames (<first> to <last>), <d>
// dropped", without the line's end.
void PrintRecordingCamera(const RecordingCameraInfo& camera, std::string_view layout);

}  // namespace opticap::cli
