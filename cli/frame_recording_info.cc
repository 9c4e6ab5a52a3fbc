// `opticap info` for a frame recording (.ocfr).

#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "info_command.h"
#include "opticap/io/frame_recording.h"

namespace opticap::cli {
namespace {

const char* FormatName(core::PixelFormat format) {
  return format == core::PixelFormat::kMono16 ? "Mono16" : "Mono8";
}

}  // namespace

void PrintFrameRecordingInfo(const std::filesystem::path& path, bool json) {
  const io::FrameRecordingSummary summary = io::SummarizeFrameRecording(path);
  std::int64_t dropped = 0;
  for (const io::FrameRecordingCameraSummary& camera : summary.cameras) dropped += camera.dropped;

  if (json) {
    nlohmann::ordered_json out;
    out["file"] = path.string();
    out["format"] = "frame_recording";
    out["version"] = io::kFrameRecordingVersion;
    out["camera_count"] = summary.header.cameras.size();
    out["records"] = summary.records;
    out["dropped"] = dropped;
    out["file_bytes"] = summary.file_bytes;
    out["pixel_bytes"] = summary.pixel_bytes;
    nlohmann::ordered_json cameras = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < summary.cameras.size(); ++i) {
      const io::FrameRecordingCamera& camera = summary.header.cameras[i];
      const io::FrameRecordingCameraSummary& counts = summary.cameras[i];
      cameras.push_back({{"name", camera.name},
                         {"width_px", camera.image_size.width_px},
                         {"height_px", camera.image_size.height_px},
                         {"pixel_format", FormatName(camera.pixel_format)},
                         {"frame_rate_hz", camera.frame_rate_hz},
                         {"frames", counts.frames},
                         {"dropped", counts.dropped},
                         {"first_frame", counts.first_frame_index},
                         {"last_frame", counts.last_frame_index}});
    }
    out["cameras"] = cameras;
    std::cout << out.dump(2) << "\n";
    return;
  }

  std::printf("file:             %s\n", path.string().c_str());
  std::printf("format:           opticap frame recording, version %d\n", io::kFrameRecordingVersion);
  std::printf("cameras:          %zu\n", summary.header.cameras.size());
  std::printf("frames:           %lld (%lld dropped)\n", static_cast<long long>(summary.records),
              static_cast<long long>(dropped));
  const double ratio = summary.file_bytes > 0 ? static_cast<double>(summary.pixel_bytes) / summary.file_bytes : 0.0;
  std::printf("size:             %lld bytes (%lld bytes of pixels uncompressed, %.1f : 1)\n",
              static_cast<long long>(summary.file_bytes), static_cast<long long>(summary.pixel_bytes), ratio);
  for (std::size_t i = 0; i < summary.cameras.size(); ++i) {
    const io::FrameRecordingCamera& camera = summary.header.cameras[i];
    const io::FrameRecordingCameraSummary& counts = summary.cameras[i];
    std::printf("  %-16s %d x %d %s, ", camera.name.c_str(), camera.image_size.width_px, camera.image_size.height_px,
                FormatName(camera.pixel_format));
    if (camera.frame_rate_hz > 0.0) {
      std::printf("%g Hz, ", camera.frame_rate_hz);
    } else {
      std::printf("rate unknown, ");
    }
    std::printf("%lld frames", static_cast<long long>(counts.frames));
    if (counts.frames > 0) {
      std::printf(" (%lld to %lld)", static_cast<long long>(counts.first_frame_index),
                  static_cast<long long>(counts.last_frame_index));
    }
    std::printf(", %lld dropped\n", static_cast<long long>(counts.dropped));
  }
}

}  // namespace opticap::cli
