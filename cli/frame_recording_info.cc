// `opticap info` for a frame recording (.ocfr).

#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "info_command.h"
#include "opticap/io/frame_recording.h"
#include "recording_info.h"

namespace opticap::cli {
namespace {

const char* FormatName(core::PixelFormat format) {
  return format == core::PixelFormat::kMono16 ? "Mono16" : "Mono8";
}

}  // namespace

void PrintFrameRecordingInfo(const std::filesystem::path& path, bool json) {
  const io::FrameRecordingSummary summary = io::SummarizeFrameRecording(path);
  const RecordingInfo info = MakeRecordingInfo(path, "frame recording", io::kFrameRecordingVersion, summary);

  if (json) {
    nlohmann::ordered_json out = RecordingJson(info);
    out["file_bytes"] = summary.file_bytes;
    out["pixel_bytes"] = summary.pixel_bytes;
    nlohmann::ordered_json cameras = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < info.cameras.size(); ++i) {
      const nlohmann::ordered_json format = {{"pixel_format", FormatName(summary.header.cameras[i].pixel_format)}};
      cameras.push_back(RecordingCameraJson(info.cameras[i], format, nlohmann::ordered_json::object()));
    }
    out["cameras"] = cameras;
    std::cout << out.dump(2) << "\n";
    return;
  }

  PrintRecordingHead(info, "frames:");
  const double ratio = summary.file_bytes > 0 ? static_cast<double>(summary.pixel_bytes) / summary.file_bytes : 0.0;
  std::printf("size:             %lld bytes (%lld bytes of pixels uncompressed, %.1f : 1)\n",
              static_cast<long long>(summary.file_bytes), static_cast<long long>(summary.pixel_bytes), ratio);
  for (std::size_t i = 0; i < info.cameras.size(); ++i) {
    PrintRecordingCamera(info.cameras[i], std::string(" ") + FormatName(summary.header.cameras[i].pixel_format));
    std::printf("\n");
  }
}

}  // namespace opticap::cli
