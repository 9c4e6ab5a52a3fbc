#pragma once
// Counts from reconstructing one frame (reconstruct_frame.h) that a caller
// sums over a take to warn about bad input: cameras that delivered nothing,
// centroids that could not be used.

namespace opticap::triangulate {

struct FrameReconstructionStats {
  int dropped_cameras = 0;          // CameraFrame::dropped
  int non_finite_centroids = 0;     // NaN or infinite position: skipped
  int outside_image_centroids = 0;  // outside the image, or no ray through them: skipped
  int unused_centroids = 0;         // usable, but in no point (ghosts, markers seen once)
  int predicted_points = 0;         // points that continue a prediction
  int new_points = 0;               // points found without one

  FrameReconstructionStats& operator+=(const FrameReconstructionStats& other) {
    dropped_cameras += other.dropped_cameras;
    non_finite_centroids += other.non_finite_centroids;
    outside_image_centroids += other.outside_image_centroids;
    unused_centroids += other.unused_centroids;
    predicted_points += other.predicted_points;
    new_points += other.new_points;
    return *this;
  }
};

}  // namespace opticap::triangulate
