#pragma once
// Stage 1 over a whole capture: every frame of every camera through
// DetectBlobs, written as an observation recording (io/observation_recording.h,
// docs/formats.md "Observation recording"). What `opticap detect` runs.
//
// The input is either
// - a capture folder as `opticap synth` writes it: DIR/images/<camera>/
//   FFFFFF.png (or .pgm), the cameras those of DIR/rig.toml when it is there
//   (in its order, with its image sizes and frame rate), else the folders
//   under DIR/images in name order (image size from each one's first frame,
//   frame rate unknown). Frames run from 0 to the highest frame any camera
//   has; a frame missing from a camera's folder is a dropped frame. Images
//   carry no timestamps: timestamp_ns is -1. A folder holding frames.ocfr
//   and no images/ is read as that recording;
// - a frame recording (.ocfr, io/frame_recording.h): its records in order,
//   dropped ones staying dropped, timestamps carried over.
//
// The output does not depend on the thread count.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <vector>

#include "opticap/detect/blob_detector.h"

namespace opticap::detect {

struct DetectCaptureOptions {
  std::filesystem::path input;     // capture folder or frame recording
  std::filesystem::path output;    // the observation recording (.ocob) to write
  std::filesystem::path csv_path;  // also io::WriteObservationCsv here; empty: no CSV
  BlobDetectorOptions blobs;
  int threads = 0;  // detection threads; 0: one per core
  // Called now and then with the fraction done, 0 to 1 (may be empty).
  std::function<void(double)> progress;

  // Throws core::Error when input or output is empty, threads is negative
  // or the blob options are out of range.
  void Check() const;
};

enum class CaptureInputKind { kImageFolder, kFrameRecording };

struct DetectCaptureReport {
  CaptureInputKind input_kind = CaptureInputKind::kImageFolder;
  int camera_count = 0;
  std::int64_t frame_count = 0;     // highest frame index + 1, over all cameras
  std::int64_t camera_frames = 0;   // records written, dropped ones included
  std::int64_t dropped_frames = 0;
  std::int64_t centroids = 0;
  std::int64_t merged = 0;          // centroids flagged merged
  std::vector<std::int64_t> centroids_per_camera;
  BlobDetectionStats stats;         // summed over every frame

  // Centroids per delivered camera frame (0 when none was delivered).
  double MeanCentroidsPerFrame() const;
};

// Runs the detector over `options.input` and writes `options.output`, then
// the CSV, each atomically: nothing appears at the output when it fails.
// Errors: core::FileError naming the file at fault (a missing input, a
// folder without images, an unreadable or wrongly sized image, a corrupt
// recording, an output that cannot be written); core::Error for bad options.
DetectCaptureReport DetectCapture(const DetectCaptureOptions& options);

}  // namespace opticap::detect
