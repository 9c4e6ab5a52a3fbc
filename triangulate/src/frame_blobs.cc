#include "frame_blobs.h"

#include <string>

#include "opticap/core/error.h"

namespace opticap::triangulate {

void FrameBlobs::Prepare(const PreparedRig& rig, std::span<const core::CameraFrame> frames,
                         FrameReconstructionStats* stats) {
  const int camera_count = rig.CameraCount();
  if (static_cast<int>(frames.size()) != camera_count) {
    throw core::Error("reconstruction: " + std::to_string(frames.size()) + " camera frames for a rig of " +
                      std::to_string(camera_count) + " cameras");
  }
  blobs_.clear();
  camera_begin_.assign(1, 0);
  bool have_frame = false;
  for (int c = 0; c < camera_count; ++c) {
    const core::CameraFrame& frame = frames[static_cast<std::size_t>(c)];
    if (frame.camera.value() != c) {
      throw core::Error("reconstruction: frame " + std::to_string(c) + " is from camera " +
                        std::to_string(frame.camera.value()) + ", expected the rig's order");
    }
    if (frame.dropped) {
      ++stats->dropped_cameras;
    } else {
      if (have_frame && frame.frame != frame_) {
        throw core::Error("reconstruction: camera " + std::to_string(c) + " delivered frame " +
                          std::to_string(frame.frame) + " with frame " + std::to_string(frame_));
      }
      have_frame = true;
      frame_ = frame.frame;
      const PreparedCamera& camera = rig.Camera(c);
      for (std::size_t i = 0; i < frame.centroids.size(); ++i) {
        const core::Centroid& centroid = frame.centroids[i];
        if (!centroid.position_px.allFinite()) {
          ++stats->non_finite_centroids;
          continue;
        }
        const std::optional<Eigen::Vector2d> normalized =
            camera.camera.InImage(centroid.position_px) ? camera.NormalizedFromPixel(centroid.position_px)
                                                        : std::nullopt;
        if (!normalized) {
          ++stats->outside_image_centroids;
          continue;
        }
        FrameBlob blob;
        blob.ray.camera = c;
        blob.ray.blob = static_cast<int>(blobs_.size());
        blob.ray.pixel_px = centroid.position_px;
        blob.ray.normalized = *normalized;
        blob.ray.direction_in_world = camera.RayDirectionInWorld(*normalized);
        blob.centroid = static_cast<int>(i);
        blob.merged = centroid.merged;
        blob.roundness = centroid.roundness;
        blob.diameter_px = centroid.diameter_px;
        blobs_.push_back(blob);
      }
    }
    camera_begin_.push_back(static_cast<int>(blobs_.size()));
  }
  if (!have_frame && !frames.empty()) frame_ = frames.front().frame;
}

void FrameBlobs::BuildIndex() {
  sorted_blobs_.resize(blobs_.size());
  sorted_x_.resize(blobs_.size());
  for (int c = 0; c < CameraCount(); ++c) {
    const auto begin = sorted_blobs_.begin() + Begin(c);
    const auto end = sorted_blobs_.begin() + End(c);
    for (int b = Begin(c); b < End(c); ++b) sorted_blobs_[static_cast<std::size_t>(b)] = b;
    std::sort(begin, end, [this](int a, int b) {
      return blobs_[static_cast<std::size_t>(a)].ray.normalized.x() <
             blobs_[static_cast<std::size_t>(b)].ray.normalized.x();
    });
  }
  for (std::size_t k = 0; k < blobs_.size(); ++k) {
    sorted_x_[k] = blobs_[static_cast<std::size_t>(sorted_blobs_[k])].ray.normalized.x();
  }
}

void FrameBlobs::FullCapacity(std::vector<int>* capacity) const {
  capacity->resize(blobs_.size());
  for (std::size_t b = 0; b < blobs_.size(); ++b) (*capacity)[b] = blobs_[b].merged ? 2 : 1;
}

int FrameBlobs::CountUnused(std::span<const int> capacity) const {
  int unused = 0;
  for (std::size_t b = 0; b < blobs_.size(); ++b) unused += capacity[b] == (blobs_[b].merged ? 2 : 1) ? 1 : 0;
  return unused;
}

FramePoint FrameBlobs::MakePoint(const TriangulatedPoint& point, std::span<const PointRay> rays, int prediction) const {
  FramePoint out;
  out.p_in_world = point.p_in_world;
  out.residual_m = point.residual_m;
  out.reprojection_rms_px = point.reprojection_rms_px;
  out.prediction = prediction;
  out.blobs.reserve(rays.size());
  for (const PointRay& ray : rays) {
    out.blobs.push_back({ray.camera, blobs_[static_cast<std::size_t>(ray.blob)].centroid});
    if (ray.camera < 32) out.camera_mask |= std::uint32_t{1} << ray.camera;
  }
  std::sort(out.blobs.begin(), out.blobs.end(),
            [](const BlobRef& a, const BlobRef& b) { return a.camera < b.camera; });
  return out;
}

}  // namespace opticap::triangulate
