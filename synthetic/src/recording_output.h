#pragma once
// Frames of a synthetic capture written as a frame recording (internal to
// synthetic; io/frame_recording.h holds the format).

#include <cmath>
#include <cstdint>

#include "opticap/core/image.h"
#include "opticap/core/rig.h"
#include "opticap/io/frame_recording.h"

namespace opticap::synthetic::internal {

inline io::FrameRecordingHeader RecordingHeader(const core::Rig& rig, core::PixelFormat format) {
  io::FrameRecordingHeader header;
  for (const core::Camera& camera : rig.cameras) {
    header.cameras.push_back({camera.name, camera.image_size, format, rig.frame_rate_hz});
  }
  return header;
}

// When a camera exposed a frame, on the rig's clock: nanoseconds from one
// second before frame 0 (so that cameras running early still have
// non-negative timestamps), including the camera's time offset.
inline std::int64_t ExposureTimestampNs(std::int64_t frame, double rate_hz, const core::Camera& camera) {
  const double seconds = 1.0 + static_cast<double>(frame) / rate_hz + camera.time_offset_s;
  return static_cast<std::int64_t>(std::llround(seconds * 1e9));
}

// One record: a dropped frame carries no pixels.
inline void WriteRecord(io::FrameRecordingWriter& writer, int camera_index, std::int64_t frame,
                        std::int64_t timestamp_ns, bool dropped, core::Image& image) {
  io::FrameRecord record;
  record.camera_index = camera_index;
  record.frame_index = frame;
  record.timestamp_ns = timestamp_ns;
  record.dropped = dropped;
  if (!dropped) record.image = std::move(image);
  writer.Write(record);
  if (!dropped) image = std::move(record.image);
}

}  // namespace opticap::synthetic::internal
