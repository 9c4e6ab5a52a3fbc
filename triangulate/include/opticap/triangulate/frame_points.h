#pragma once
// Unlabelled 3D points reconstructed from one frame of 2D observations: the
// output of correspondence + triangulation, the input of tracking.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "opticap/triangulate/frame_reconstruction_stats.h"

namespace opticap::triangulate {

// One 2D blob that contributed a ray to a point: the rig's camera index and
// the index of the centroid in that camera's CameraFrame::centroids.
struct BlobRef {
  int camera = -1;
  int centroid = -1;

  friend bool operator==(const BlobRef&, const BlobRef&) = default;
};

struct FramePoint {
  Eigen::Vector3d p_in_world = Eigen::Vector3d::Zero();  // metres
  // RMS perpendicular distance of the contributing rays from the point.
  double residual_m = 0.0;
  // RMS distance between the point's projections and the blobs, in pixels.
  double reprojection_rms_px = 0.0;
  std::uint32_t camera_mask = 0;  // bit i: rig camera i contributed (cameras ≥ 32 not flagged)
  std::vector<BlobRef> blobs;     // one per contributing camera
  // Index of the prediction (see ReconstructFrame) this point continues;
  // -1 for a point found without one.
  int prediction = -1;
};

struct FramePoints {
  std::int64_t frame = 0;
  std::vector<FramePoint> points;
  FrameReconstructionStats stats;  // what the reconstruction skipped or left over
};

}  // namespace opticap::triangulate
