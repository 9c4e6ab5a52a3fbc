#include "opticap/io/observation_frames.h"

#include <algorithm>
#include <string>

#include "opticap/core/error.h"

namespace opticap::io {

void ObservationFramesOptions::Check() const {
  if (reorder_window_frames < 0 || reorder_window_frames > 1 << 16) {
    throw core::Error("observation frames: reorder_window_frames must be in 0..65536");
  }
}

ObservationFrameReader::ObservationFrameReader(ObservationRecordingReader& reader,
                                               const ObservationFramesOptions& options)
    : reader_(reader), options_(options), pending_(reader.Header().cameras.size()) {
  options_.Check();
}

void ObservationFrameReader::Fill() {
  const auto complete = [&] {
    for (const auto& queue : pending_) {
      if (queue.empty() || queue.back().frame < next_frame_) return false;
    }
    return true;
  };
  core::CameraFrame record;
  while (!at_end_ && !complete() && newest_frame_ - next_frame_ < options_.reorder_window_frames) {
    if (!reader_.Next(record)) {
      at_end_ = true;
      break;
    }
    if (record.frame < next_frame_) {
      throw core::FileError(reader_.Path(), "record " + std::to_string(reader_.RecordCount()) + " (camera " +
                                                reader_.Header().cameras[record.camera.value()].name +
                                                ", frame " + std::to_string(record.frame) +
                                                ") arrives after frame " + std::to_string(next_frame_ - 1) +
                                                " was complete; records may be at most " +
                                                std::to_string(options_.reorder_window_frames) +
                                                " frames out of order");
    }
    newest_frame_ = std::max(newest_frame_, record.frame);
    // The reader guarantees increasing frames per camera, so appending keeps
    // each queue in frame order.
    pending_[static_cast<std::size_t>(record.camera.value())].push_back(record);
  }
}

bool ObservationFrameReader::Next(std::vector<core::CameraFrame>& frames) {
  Fill();
  if (at_end_ && next_frame_ > newest_frame_) return false;
  frames.resize(pending_.size());
  for (std::size_t camera = 0; camera < pending_.size(); ++camera) {
    core::CameraFrame& frame = frames[camera];
    auto& queue = pending_[camera];
    if (!queue.empty() && queue.front().frame == next_frame_) {
      frame = std::move(queue.front());
      queue.pop_front();
      if (frame.dropped) ++stats_.dropped_records;
    } else {
      frame.camera = core::CameraId(static_cast<int>(camera));
      frame.frame = next_frame_;
      frame.timestamp_ns = -1;
      frame.dropped = true;
      frame.centroids.clear();
      ++stats_.missing_records;
    }
  }
  ++next_frame_;
  ++stats_.frames;
  return true;
}

}  // namespace opticap::io
