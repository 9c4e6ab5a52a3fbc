#pragma once
// Whole frames out of an observation recording: for each frame index, one
// core::CameraFrame per camera of the recording, as the reconstruction needs
// them. Records may come in any order within a window of frames (a live
// capture writes them as cameras deliver); a camera that has no record for a
// frame — it dropped out, or the recording lost the record — gives a dropped
// frame there, so a camera that stops costs its own frames, not the take.

#include <cstdint>
#include <deque>
#include <vector>

#include "opticap/core/observation.h"
#include "opticap/io/observation_recording.h"

namespace opticap::io {

struct ObservationFramesOptions {
  // How many frames a record may arrive late, behind the newest frame seen
  // from any camera. A record older than the frame already handed out is an
  // error.
  int reorder_window_frames = 16;

  void Check() const;  // throws core::Error
};

struct ObservationFramesStats {
  std::int64_t frames = 0;            // frames handed out
  std::int64_t missing_records = 0;   // (camera, frame) without a record, handed out as dropped
  std::int64_t dropped_records = 0;   // records the camera itself marked dropped
};

class ObservationFrameReader {
 public:
  // `reader` must outlive this object; its header has been read.
  explicit ObservationFrameReader(ObservationRecordingReader& reader,
                                  const ObservationFramesOptions& options = {});

  // The next frame index into `frames` (resized to the camera count;
  // frames[i].camera == i), frame indices 0, 1, 2, … up to the last frame
  // any camera recorded, with no index skipped. False at the end. Throws the
  // reader's core::FileError for a corrupt file, and a core::FileError
  // naming the file when a record arrives after its frame was handed out.
  bool Next(std::vector<core::CameraFrame>& frames);

  // The frame index the last Next() handed out; -1 before the first.
  std::int64_t Frame() const { return next_frame_ - 1; }
  const ObservationFramesStats& Stats() const { return stats_; }

 private:
  // Reads records until every camera has one beyond next_frame_, the
  // newest frame is a window ahead, or the file ends.
  void Fill();

  ObservationRecordingReader& reader_;
  ObservationFramesOptions options_;
  std::vector<std::deque<core::CameraFrame>> pending_;  // per camera, frame order
  std::int64_t next_frame_ = 0;
  std::int64_t newest_frame_ = -1;
  bool at_end_ = false;
  ObservationFramesStats stats_;
};

}  // namespace opticap::io
