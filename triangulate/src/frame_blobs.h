#pragma once
// The usable blobs of one frame, camera by camera, as rays: what both
// ReconstructFrame and BruteForceReconstructFrame start from. Every centroid
// is undistorted once; non-finite ones, ones outside the image and ones
// without a ray are skipped and counted. An optional index (each camera's
// blobs sorted by undistorted x) finds the blobs near a projection without
// looking at all of them.

#include <algorithm>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "opticap/core/observation.h"
#include "opticap/triangulate/frame_points.h"
#include "opticap/triangulate/frame_reconstruction_stats.h"
#include "opticap/triangulate/point_triangulation.h"
#include "opticap/triangulate/prepared_rig.h"

namespace opticap::triangulate {

struct FrameBlob {
  PointRay ray;       // ray.blob is this blob's index in FrameBlobs
  int centroid = -1;  // index in CameraFrame::centroids
  bool merged = false;
  // The blob's shape (core::Centroid): a marker's image is round, so a low
  // roundness marks a blob that may be two touching markers even when the
  // detector did not flag it merged.
  double roundness = 1.0;
  double diameter_px = 0.0;
};

class FrameBlobs {
 public:
  // Throws core::Error when there is not one frame per rig camera in rig
  // order, or when the cameras that delivered disagree on the frame index.
  // Counts dropped cameras and skipped centroids into *stats.
  void Prepare(const PreparedRig& rig, std::span<const core::CameraFrame> frames, FrameReconstructionStats* stats);

  // Sorts each camera's blobs by undistorted normalised x, for ForEachNearProjection.
  void BuildIndex();

  int CameraCount() const { return static_cast<int>(camera_begin_.size()) - 1; }
  int Begin(int camera) const { return camera_begin_[static_cast<std::size_t>(camera)]; }
  int End(int camera) const { return camera_begin_[static_cast<std::size_t>(camera) + 1]; }
  int Size() const { return static_cast<int>(blobs_.size()); }
  const FrameBlob& operator[](int index) const { return blobs_[static_cast<std::size_t>(index)]; }
  std::int64_t Frame() const { return frame_; }

  // How many points each blob may serve: 2 when flagged merged, else 1.
  void FullCapacity(std::vector<int>* capacity) const;
  // Blobs whose capacity is still full: used by no point.
  int CountUnused(std::span<const int> capacity) const;
  // The output point of `point`, made of `rays` (the ones it used).
  FramePoint MakePoint(const TriangulatedPoint& point, std::span<const PointRay> rays, int prediction) const;

  // Calls visit(index, distance2_px2) for each blob of `camera` (whose
  // prepared camera is `prepared`) within radius_px of the projection of
  // p_in_world with the full camera model, except those for which
  // skip(index) holds. The blobs are first narrowed in normalised
  // coordinates (PreparedCamera::min_pixels_per_normalized), so the full
  // projection is computed only when a blob is near. Needs BuildIndex.
  template <typename Skip, typename Visit>
  void ForEachNearProjection(const PreparedCamera& prepared, int camera, const Eigen::Vector3d& p_in_world,
                             double radius_px, Skip&& skip, Visit&& visit) const {
    Eigen::Vector2d normalized;
    if (!prepared.NormalizedFromWorld(p_in_world, &normalized)) return;
    const double radius = prepared.min_pixels_per_normalized > 0.0 ? radius_px / prepared.min_pixels_per_normalized
                                                                   : std::numeric_limits<double>::infinity();
    const double radius2 = radius * radius;
    const double radius2_px2 = radius_px * radius_px;
    bool projected = false;
    Eigen::Vector2d pixel_px;
    const auto begin = sorted_x_.begin() + Begin(camera);
    const auto end = sorted_x_.begin() + End(camera);
    const double x_max = normalized.x() + radius;
    for (auto it = std::lower_bound(begin, end, normalized.x() - radius); it != end && *it <= x_max; ++it) {
      const int index = sorted_blobs_[static_cast<std::size_t>(it - sorted_x_.begin())];
      if (skip(index)) continue;
      const PointRay& ray = blobs_[static_cast<std::size_t>(index)].ray;
      if ((ray.normalized - normalized).squaredNorm() > radius2) continue;
      if (!projected) {
        prepared.PixelFromWorld(p_in_world, &pixel_px);
        projected = true;
      }
      const double distance2_px2 = (ray.pixel_px - pixel_px).squaredNorm();
      if (distance2_px2 <= radius2_px2) visit(index, distance2_px2);
    }
  }

 private:
  std::vector<FrameBlob> blobs_;
  std::vector<int> camera_begin_{0};
  // Blob indices sorted by camera, then undistorted x, and their undistorted x.
  std::vector<int> sorted_blobs_;
  std::vector<double> sorted_x_;
  std::int64_t frame_ = 0;
};

}  // namespace opticap::triangulate
