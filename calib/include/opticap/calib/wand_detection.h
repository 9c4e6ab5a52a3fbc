#pragma once
// Finding a calibration wand among the blobs of one camera frame: the subset
// of centroids that lies on one image line with the wand's gap ratios, each
// blob assigned the wand marker it images.
//
// Centroids are first undistorted with the camera's intrinsics and mapped to
// an ideal pinhole image of the same focal lengths, so that the tolerances
// (CalibrationWand::collinearity_tolerance_px, ratio_tolerance) are in pixels
// of a straight-line image. A candidate set has the wand's marker count, its
// inner blobs within the collinearity tolerance of the line through its two
// end blobs, and every ratio of two consecutive image gaps within
// ratio_tolerance (relative) of the wand's, read forwards or backwards; the
// direction that matches names the ends. With four markers or more the
// cross-ratios of consecutive four markers, which perspective leaves
// unchanged, must match as well. A frame with no such set, or with a marker
// hidden, has no wand; a frame with two candidate sets (or one that reads
// both ways) is ambiguous and is dropped too.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "opticap/core/calibration_objects.h"
#include "opticap/core/camera.h"
#include "opticap/core/ids.h"
#include "opticap/core/observation.h"

namespace opticap::calib {

struct WandDetectionOptions {
  // Frames with more blobs than this are skipped (the candidate search grows
  // with the cube of the blob count).
  int max_blobs = 32;
  // Blobs flagged as two touching markers are left out.
  bool skip_merged = true;

  // Throws core::Error naming the first option out of range.
  void Check() const;
};

enum class WandFrameStatus {
  kFound,
  kNotFound,   // no set of blobs reads as the wand (or a marker is hidden)
  kAmbiguous,  // more than one set does
  kTooManyBlobs,
};

struct WandFrameDetection {
  WandFrameStatus status = WandFrameStatus::kNotFound;
  // With kFound: per wand marker (the wand's order), the index of its blob
  // in the frame's centroids and the blob's measured (distorted) pixel.
  std::vector<int> blob_of_marker;
  std::vector<Eigen::Vector2d> marker_px;
};

// The wand in one camera frame's centroids.
WandFrameDetection FindWandInFrame(const core::Camera& camera, const core::CalibrationWand& wand,
                                   std::span<const core::Centroid> centroids, const WandDetectionOptions& options = {});

// One camera's view of the wand in one frame.
struct WandObservation {
  core::CameraId camera;
  std::int64_t frame = 0;
  std::vector<Eigen::Vector2d> marker_px;  // per wand marker, measured pixel
};

struct WandDetectionCameraCount {
  std::string camera_name;
  core::CameraId camera;
  int frames = 0;  // frames the camera delivered
  int wand_found = 0;
  int ambiguous = 0;
  int too_many_blobs = 0;
};

struct WandDetectionReport {
  // Sorted by frame, then camera id.
  std::vector<WandObservation> observations;
  // One per camera, in the order of the cameras given.
  std::vector<WandDetectionCameraCount> per_camera;
};

// The wand in every camera frame. Each frame's camera is looked up by id in
// `cameras` (only intrinsics and distortion are used). Throws core::Error
// for a frame of an unknown camera, a camera frame given twice, or an
// invalid wand or options.
WandDetectionReport DetectWand(std::span<const core::Camera> cameras, const core::CalibrationWand& wand,
                               std::span<const core::CameraFrame> frames, const WandDetectionOptions& options = {});

}  // namespace opticap::calib
