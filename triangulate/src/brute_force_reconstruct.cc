#include "opticap/triangulate/brute_force_reconstruct.h"

#include <algorithm>
#include <vector>

#include "frame_blobs.h"
#include "opticap/triangulate/point_triangulation.h"

namespace opticap::triangulate {
namespace {

struct Candidate {
  std::vector<PointRay> rays;
  TriangulatedPoint point;
};

// The blob of `camera` nearest to the projection of p_in_world, if within
// max_reprojection_px; -1 otherwise.
int NearestBlob(const PreparedRig& rig, const FrameBlobs& blobs, int camera, const Eigen::Vector3d& p_in_world,
                const TriangulationOptions& options) {
  Eigen::Vector2d pixel;
  if (!rig.Camera(camera).PixelFromWorld(p_in_world, &pixel)) return -1;
  int nearest = -1;
  double nearest_px = options.max_reprojection_px;
  for (int b = blobs.Begin(camera); b < blobs.End(camera); ++b) {
    const double distance_px = (blobs[b].ray.pixel_px - pixel).norm();
    if (distance_px <= nearest_px) {
      nearest_px = distance_px;
      nearest = b;
    }
  }
  return nearest;
}

}  // namespace

FramePoints BruteForceReconstructFrame(const PreparedRig& rig, std::span<const core::CameraFrame> frames,
                                       const TriangulationOptions& options) {
  options.Check();
  FramePoints out;
  FrameBlobs blobs;
  blobs.Prepare(rig, frames, &out.stats);
  out.frame = blobs.Frame();
  const int camera_count = rig.CameraCount();

  std::vector<Candidate> candidates;
  for (int a = 0; a < camera_count; ++a) {
    for (int b = a + 1; b < camera_count; ++b) {
      for (int i = blobs.Begin(a); i < blobs.End(a); ++i) {
        for (int j = blobs.Begin(b); j < blobs.End(b); ++j) {
          std::vector<PointRay> rays = {blobs[i].ray, blobs[j].ray};
          const std::optional<Eigen::Vector3d> p = TriangulateDlt(rig, rays);
          if (!p || !WithinGates(MeasureRay(rig, rays[0], *p), options) ||
              !WithinGates(MeasureRay(rig, rays[1], *p), options)) {
            continue;
          }
          for (int c = 0; c < camera_count; ++c) {
            if (c == a || c == b) continue;
            const int nearest = NearestBlob(rig, blobs, c, *p, options);
            if (nearest >= 0) rays.push_back(blobs[nearest].ray);
          }
          if (static_cast<int>(rays.size()) < options.min_rays_new) continue;
          const std::optional<TriangulatedPoint> point =
              TriangulateRays(rig, rays, options.min_rays_new, options, /*refine=*/false);
          if (!point) continue;
          rays.resize(static_cast<std::size_t>(point->ray_count));
          candidates.push_back({std::move(rays), *point});
        }
      }
    }
  }

  std::stable_sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) {
    if (x.point.ray_count != y.point.ray_count) return x.point.ray_count > y.point.ray_count;
    return x.point.cost < y.point.cost;
  });
  std::vector<int> capacity;
  blobs.FullCapacity(&capacity);
  for (Candidate& candidate : candidates) {
    const bool free = std::all_of(candidate.rays.begin(), candidate.rays.end(), [&capacity](const PointRay& ray) {
      return capacity[static_cast<std::size_t>(ray.blob)] > 0;
    });
    if (!free) continue;
    const std::optional<TriangulatedPoint> point =
        TriangulateRays(rig, candidate.rays, options.min_rays_new, options, /*refine=*/true);
    if (!point) continue;
    const std::span<const PointRay> used = std::span<const PointRay>(candidate.rays).first(
        static_cast<std::size_t>(point->ray_count));
    for (const PointRay& ray : used) --capacity[static_cast<std::size_t>(ray.blob)];
    out.points.push_back(blobs.MakePoint(*point, used, -1));
    ++out.stats.new_points;
  }
  out.stats.unused_centroids = blobs.CountUnused(capacity);
  return out;
}

}  // namespace opticap::triangulate
