#include "recording_info.h"

#include <algorithm>
#include <cstdio>

namespace opticap::cli {
namespace {

void Append(nlohmann::ordered_json& out, const nlohmann::ordered_json& fields) {
  for (const auto& [key, value] : fields.items()) out[key] = value;
}

}  // namespace

std::int64_t RecordingInfo::Dropped() const {
  std::int64_t dropped = 0;
  for (const RecordingCameraInfo& camera : cameras) dropped += camera.dropped;
  return dropped;
}

nlohmann::ordered_json RecordingJson(const RecordingInfo& info) {
  std::string format(info.kind);
  std::replace(format.begin(), format.end(), ' ', '_');
  nlohmann::ordered_json out;
  out["file"] = info.path.string();
  out["format"] = format;
  out["version"] = info.version;
  out["camera_count"] = info.cameras.size();
  out["records"] = info.records;
  out["dropped"] = info.Dropped();
  return out;
}

nlohmann::ordered_json RecordingCameraJson(const RecordingCameraInfo& camera,
                                           const nlohmann::ordered_json& after_size,
                                           const nlohmann::ordered_json& after_dropped) {
  nlohmann::ordered_json out;
  out["name"] = camera.name;
  out["width_px"] = camera.image_size.width_px;
  out["height_px"] = camera.image_size.height_px;
  Append(out, after_size);
  out["frame_rate_hz"] = camera.frame_rate_hz;
  out["frames"] = camera.frames;
  out["dropped"] = camera.dropped;
  Append(out, after_dropped);
  out["first_frame"] = camera.first_frame_index;
  out["last_frame"] = camera.last_frame_index;
  return out;
}

void PrintRecordingHead(const RecordingInfo& info, std::string_view records_label) {
  std::printf("file:             %s\n", info.path.string().c_str());
  std::printf("format:           opticap %.*s, version %d\n", static_cast<int>(info.kind.size()), info.kind.data(),
              info.version);
  std::printf("cameras:          %zu\n", info.cameras.size());
  std::printf("%-17.*s %lld (%lld dropped)\n", static_cast<int>(records_label.size()), records_label.data(),
              static_cast<long long>(info.records), static_cast<long long>(info.Dropped()));
}

void PrintRecordingCamera(const RecordingCameraInfo& camera, std::string_view layout) {
  std::printf("  %-16s %d x %d%.*s, ", camera.name.c_str(), camera.image_size.width_px, camera.image_size.height_px,
              static_cast<int>(layout.size()), layout.data());
  if (camera.frame_rate_hz > 0.0) {
    std::printf("%g Hz, ", camera.frame_rate_hz);
  } else {
    std::printf("rate unknown, ");
  }
  std::printf("%lld frames", static_cast<long long>(camera.frames));
  if (camera.frames > 0) {
    std::printf(" (%lld to %lld)", static_cast<long long>(camera.first_frame_index),
                static_cast<long long>(camera.last_frame_index));
  }
  std::printf(", %lld dropped", static_cast<long long>(camera.dropped));
}

}  // namespace opticap::cli
