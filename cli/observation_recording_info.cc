// `opticap info` for an observation recording (.ocob).

#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "info_command.h"
#include "opticap/io/observation_recording.h"
#include "recording_info.h"

namespace opticap::cli {
namespace {

double PerFrame(std::int64_t centroids, std::int64_t frames, std::int64_t dropped) {
  const std::int64_t delivered = frames - dropped;
  return delivered > 0 ? static_cast<double>(centroids) / static_cast<double>(delivered) : 0.0;
}

}  // namespace

void PrintObservationRecordingInfo(const std::filesystem::path& path, bool json) {
  const io::ObservationRecordingSummary summary = io::SummarizeObservationRecording(path);
  const RecordingInfo info =
      MakeRecordingInfo(path, "observation recording", io::kObservationRecordingVersion, summary);

  if (json) {
    nlohmann::ordered_json out = RecordingJson(info);
    out["centroids"] = summary.centroids;
    out["file_bytes"] = summary.file_bytes;
    nlohmann::ordered_json cameras = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < info.cameras.size(); ++i) {
      const io::ObservationRecordingCameraSummary& counts = summary.cameras[i];
      const nlohmann::ordered_json centroids = {{"centroids", counts.centroids}, {"merged", counts.merged}};
      cameras.push_back(RecordingCameraJson(info.cameras[i], nlohmann::ordered_json::object(), centroids));
    }
    out["cameras"] = cameras;
    std::cout << out.dump(2) << "\n";
    return;
  }

  PrintRecordingHead(info, "camera frames:");
  std::printf("centroids:        %lld (%.2f per delivered camera frame)\n", static_cast<long long>(summary.centroids),
              PerFrame(summary.centroids, summary.records, info.Dropped()));
  std::printf("size:             %lld bytes\n", static_cast<long long>(summary.file_bytes));
  for (std::size_t i = 0; i < info.cameras.size(); ++i) {
    const io::ObservationRecordingCameraSummary& counts = summary.cameras[i];
    PrintRecordingCamera(info.cameras[i], "");
    std::printf(", %lld centroids (%.2f a frame, %lld merged)\n", static_cast<long long>(counts.centroids),
                PerFrame(counts.centroids, counts.frames, counts.dropped), static_cast<long long>(counts.merged));
  }
}

}  // namespace opticap::cli
