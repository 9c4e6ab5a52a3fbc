#include "opticap/triangulate/reconstruct_frame.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <vector>

#include "frame_blobs.h"
#include "opticap/triangulate/point_triangulation.h"

namespace opticap::triangulate {

struct FrameReconstructionWorkspace::Impl {
  struct Claim {
    double distance2_px2;
    int prediction;
    int blob;
  };
  struct Candidate {
    int first_ray;  // into candidate_rays
    int ray_count;
    double cost;
  };

  struct Accepted {
    TriangulatedPoint point;
    int first_ray;  // into accepted_rays
    int ray_count;
    int prediction;  // -1 for a new point
    int min_rays;    // min_rays_continue or min_rays_new
  };

  FrameBlobs blobs;
  std::vector<int> capacity;  // per blob: how many more points it may serve
  std::vector<int> owner;     // per blob: the accepted point using it, -1 for none
  std::vector<Accepted> accepted;
  std::vector<PointRay> accepted_rays;
  std::vector<PointRay> scratch_rays;
  std::vector<PointRay> other_scratch_rays;
  // Predictions.
  std::vector<Claim> claims;
  std::vector<int> claimed_blob;  // [prediction * cameras + camera], -1 for none
  std::vector<PointRay> rays;
  // New points.
  std::vector<int> free_begin;  // per camera + 1, into free_blobs
  std::vector<int> free_blobs;
  std::vector<Eigen::Vector2d> free_normalized;  // beside free_blobs, for the epipolar scan
  std::vector<int> first_candidate;  // per blob: the first candidate holding it, -1 for none
  std::vector<char> explained;       // per blob: in a candidate of min_rays_new + kStrongSupportExtraRays rays or more
  std::vector<Candidate> candidates;
  std::vector<PointRay> candidate_rays;
  std::vector<int> heap;
};

FrameReconstructionWorkspace::FrameReconstructionWorkspace() : impl_(std::make_unique<Impl>()) {}
FrameReconstructionWorkspace::~FrameReconstructionWorkspace() = default;
FrameReconstructionWorkspace::FrameReconstructionWorkspace(FrameReconstructionWorkspace&&) noexcept = default;
FrameReconstructionWorkspace& FrameReconstructionWorkspace::operator=(FrameReconstructionWorkspace&&) noexcept =
    default;

namespace {

using Workspace = FrameReconstructionWorkspace::Impl;

// A blob in a candidate with this many rays more than min_rays_new seeds no
// further candidates: a point seen that consistently by so many cameras has
// no plausible rival, and without this rule each such blob would still be
// tried, camera pair after camera pair, with every blob near its epipolar
// line (most of the work with 16–32 cameras).
constexpr int kStrongSupportExtraRays = 2;

// The blob of `camera` nearest to the projection of p_in_world within
// radius_px (only blobs with capacity left when free_only); -1 for none.
int NearestBlob(const PreparedRig& rig, const Workspace& w, int camera, const Eigen::Vector3d& p_in_world,
                double radius_px, bool free_only, double* distance2_px2 = nullptr) {
  int nearest = -1;
  double nearest2 = std::numeric_limits<double>::infinity();
  w.blobs.ForEachNearProjection(
      rig.Camera(camera), camera, p_in_world, radius_px,
      [&w, free_only](int b) { return free_only && w.capacity[static_cast<std::size_t>(b)] <= 0; },
      [&](int b, double d2) {
        if (d2 < nearest2) {
          nearest2 = d2;
          nearest = b;
        }
      });
  if (distance2_px2 != nullptr) *distance2_px2 = nearest2;
  return nearest;
}

void Use(Workspace& w, std::span<const PointRay> rays, int delta) {
  for (const PointRay& ray : rays) w.capacity[static_cast<std::size_t>(ray.blob)] += delta;
}

std::span<const PointRay> RaysOf(const Workspace& w, const Workspace::Accepted& point) {
  return std::span<const PointRay>(w.accepted_rays).subspan(static_cast<std::size_t>(point.first_ray),
                                                             static_cast<std::size_t>(point.ray_count));
}

// Gives point `index` (new, or to be replaced) these rays; the caller has
// already counted their blobs' capacity.
void SetPoint(Workspace& w, std::size_t index, const TriangulatedPoint& point, std::span<const PointRay> rays,
              int prediction, int min_rays) {
  if (index == w.accepted.size()) w.accepted.emplace_back();
  w.accepted[index] = {point, static_cast<int>(w.accepted_rays.size()), static_cast<int>(rays.size()), prediction,
                       min_rays};
  w.accepted_rays.insert(w.accepted_rays.end(), rays.begin(), rays.end());
  for (const PointRay& ray : rays) w.owner[static_cast<std::size_t>(ray.blob)] = static_cast<int>(index);
}

// Step 1: points continuing predictions.
void ContinuePredictions(const PreparedRig& rig, std::span<const Eigen::Vector3d> predictions,
                         const TriangulationOptions& options, Workspace& w) {
  const int camera_count = rig.CameraCount();
  w.claims.clear();
  for (int c = 0; c < camera_count; ++c) {
    if (w.blobs.Begin(c) == w.blobs.End(c)) continue;
    for (std::size_t p = 0; p < predictions.size(); ++p) {
      if (!predictions[p].allFinite()) continue;
      w.blobs.ForEachNearProjection(
          rig.Camera(c), c, predictions[p], options.prediction_radius_px, [](int) { return false; },
          [&](int b, double distance2_px2) { w.claims.push_back({distance2_px2, static_cast<int>(p), b}); });
    }
  }
  // Nearest pairs first: each prediction takes one blob per camera, each
  // blob serves as many predictions as its capacity allows.
  std::sort(w.claims.begin(), w.claims.end(), [](const Workspace::Claim& a, const Workspace::Claim& b) {
    return std::tie(a.distance2_px2, a.prediction, a.blob) < std::tie(b.distance2_px2, b.prediction, b.blob);
  });
  w.claimed_blob.assign(predictions.size() * static_cast<std::size_t>(camera_count), -1);
  for (const Workspace::Claim& claim : w.claims) {
    const int camera = w.blobs[claim.blob].ray.camera;
    int& claimed = w.claimed_blob[static_cast<std::size_t>(claim.prediction * camera_count + camera)];
    int& capacity = w.capacity[static_cast<std::size_t>(claim.blob)];
    if (claimed >= 0 || capacity <= 0) continue;
    claimed = claim.blob;
    --capacity;
  }
  for (std::size_t p = 0; p < predictions.size(); ++p) {
    w.rays.clear();
    for (int c = 0; c < camera_count; ++c) {
      const int b = w.claimed_blob[p * static_cast<std::size_t>(camera_count) + static_cast<std::size_t>(c)];
      if (b >= 0) w.rays.push_back(w.blobs[b].ray);
    }
    if (w.rays.empty()) continue;
    const std::optional<TriangulatedPoint> point =
        static_cast<int>(w.rays.size()) >= options.min_rays_continue
            ? TriangulateRays(rig, w.rays, options.min_rays_continue, options, /*refine=*/true)
            : std::nullopt;
    const std::span<const PointRay> all(w.rays);
    const std::size_t used = point ? static_cast<std::size_t>(point->ray_count) : 0;
    Use(w, all.subspan(used), +1);  // give back what the point does not use
    if (point) SetPoint(w, w.accepted.size(), *point, all.first(used), static_cast<int>(p), options.min_rays_continue);
  }
}

// Blobs of each camera still free, for the pair search.
void CollectFreeBlobs(Workspace& w) {
  const int camera_count = w.blobs.CameraCount();
  w.free_begin.assign(1, 0);
  w.free_blobs.clear();
  w.free_normalized.clear();
  for (int c = 0; c < camera_count; ++c) {
    for (int b = w.blobs.Begin(c); b < w.blobs.End(c); ++b) {
      if (w.capacity[static_cast<std::size_t>(b)] <= 0) continue;
      w.free_blobs.push_back(b);
      w.free_normalized.push_back(w.blobs[b].ray.normalized);
    }
    w.free_begin.push_back(static_cast<int>(w.free_blobs.size()));
  }
}

// The seed point of two rays: the midpoint of their closest points; false
// when the rays are parallel, do not meet in front of both cameras or pass
// farther than max_ray_distance_m from it.
bool SeedPoint(const PreparedRig& rig, const PointRay& first, const PointRay& second,
               const TriangulationOptions& options, Eigen::Vector3d* p_in_world) {
  const Eigen::Vector3d& centre_1 = rig.Camera(first.camera).centre_in_world;
  const Eigen::Vector3d& centre_2 = rig.Camera(second.camera).centre_in_world;
  const Eigen::Vector3d& d1 = first.direction_in_world;
  const Eigen::Vector3d& d2 = second.direction_in_world;
  // Closest points centre_1 + s d1 and centre_2 + t d2 (unit directions).
  const Eigen::Vector3d w0 = centre_1 - centre_2;
  const double b = d1.dot(d2);
  const double d = d1.dot(w0);
  const double e = d2.dot(w0);
  const double denominator = 1.0 - b * b;
  if (!(denominator > 1e-12)) return false;
  const double s = (b * e - d) / denominator;
  const double t = (e - b * d) / denominator;
  if (!(s > 0.0 && t > 0.0)) return false;
  const Eigen::Vector3d on_1 = centre_1 + s * d1;
  const Eigen::Vector3d on_2 = centre_2 + t * d2;
  if (!((on_1 - on_2).norm() <= 2.0 * options.max_ray_distance_m)) return false;
  *p_in_world = 0.5 * (on_1 + on_2);
  return true;
}

// A candidate seeded by two blobs, with the support of the other cameras;
// false when the seed is inconsistent or the support too small.
bool MakeCandidate(const PreparedRig& rig, const TriangulationOptions& options, const PointRay& first,
                   const PointRay& second, Workspace& w) {
  Eigen::Vector3d p;
  if (!SeedPoint(rig, first, second, options, &p)) return false;
  w.rays.clear();
  w.rays.push_back(first);
  w.rays.push_back(second);
  for (int c = 0; c < rig.CameraCount(); ++c) {
    if (c == first.camera || c == second.camera || w.blobs.Begin(c) == w.blobs.End(c)) continue;
    const int b = NearestBlob(rig, w, c, p, options.max_reprojection_px, /*free_only=*/true);
    if (b >= 0) w.rays.push_back(w.blobs[b].ray);
  }
  if (static_cast<int>(w.rays.size()) < options.min_rays_new) return false;
  const std::optional<TriangulatedPoint> point =
      TriangulateRays(rig, w.rays, options.min_rays_new, options, /*refine=*/false);
  if (!point) return false;
  const int index = static_cast<int>(w.candidates.size());
  w.candidates.push_back({static_cast<int>(w.candidate_rays.size()), point->ray_count, point->cost});
  const bool strong = point->ray_count >= options.min_rays_new + kStrongSupportExtraRays;
  for (int i = 0; i < point->ray_count; ++i) {
    const PointRay& ray = w.rays[static_cast<std::size_t>(i)];
    w.candidate_rays.push_back(ray);
    int& holder = w.first_candidate[static_cast<std::size_t>(ray.blob)];
    if (holder < 0) holder = index;
    if (strong) w.explained[static_cast<std::size_t>(ray.blob)] = 1;
  }
  return true;
}

// Step 2, candidates: blob pairs within the epipolar gate, camera pair by
// camera pair. A pair already together in a candidate would seed that
// candidate again and is skipped, as are blobs already well explained
// (kStrongSupportExtraRays).
void FindCandidates(const PreparedRig& rig, const TriangulationOptions& options, Workspace& w) {
  const int camera_count = rig.CameraCount();
  w.candidates.clear();
  w.candidate_rays.clear();
  w.first_candidate.assign(static_cast<std::size_t>(w.blobs.Size()), -1);
  w.explained.assign(static_cast<std::size_t>(w.blobs.Size()), 0);
  for (int a = 0; a < camera_count; ++a) {
    const int a_begin = w.free_begin[static_cast<std::size_t>(a)];
    const int a_end = w.free_begin[static_cast<std::size_t>(a) + 1];
    if (a_begin == a_end) continue;
    for (int b = a + 1; b < camera_count; ++b) {
      const int b_begin = w.free_begin[static_cast<std::size_t>(b)];
      const int b_end = w.free_begin[static_cast<std::size_t>(b) + 1];
      if (b_begin == b_end) continue;
      const Eigen::Matrix3d& essential = rig.EssentialBFromA(a, b);
      const double gate = options.epipolar_gate_px / rig.Camera(b).camera.intrinsics.fx_px;
      for (int i = a_begin; i < a_end; ++i) {
        const int blob_a = w.free_blobs[static_cast<std::size_t>(i)];
        if (w.explained[static_cast<std::size_t>(blob_a)]) continue;
        const PointRay& ray_a = w.blobs[blob_a].ray;
        Eigen::Vector3d line = essential * ray_a.normalized.homogeneous();
        const double line_norm = line.head<2>().norm();
        if (!(line_norm > 0.0)) continue;
        line /= line_norm;
        for (int j = b_begin; j < b_end; ++j) {
          const Eigen::Vector2d& n_b = w.free_normalized[static_cast<std::size_t>(j)];
          if (!(std::abs(line.x() * n_b.x() + line.y() * n_b.y() + line.z()) <= gate)) continue;
          const int blob_b = w.free_blobs[static_cast<std::size_t>(j)];
          if (w.explained[static_cast<std::size_t>(blob_b)]) continue;
          const int holder = w.first_candidate[static_cast<std::size_t>(blob_a)];
          if (holder >= 0 && holder == w.first_candidate[static_cast<std::size_t>(blob_b)]) continue;
          MakeCandidate(rig, options, ray_a, w.blobs[blob_b].ray, w);
          if (w.explained[static_cast<std::size_t>(blob_a)]) break;
        }
      }
    }
  }
}

// Step 2, acceptance: best candidate first (most rays, then lowest cost).
void AcceptCandidates(const PreparedRig& rig, const TriangulationOptions& options, Workspace& w) {
  const auto worse = [&w](int x, int y) {
    const Workspace::Candidate& a = w.candidates[static_cast<std::size_t>(x)];
    const Workspace::Candidate& b = w.candidates[static_cast<std::size_t>(y)];
    return std::tie(b.ray_count, a.cost, x) > std::tie(a.ray_count, b.cost, y);
  };
  w.heap.resize(w.candidates.size());
  for (std::size_t i = 0; i < w.heap.size(); ++i) w.heap[i] = static_cast<int>(i);
  std::make_heap(w.heap.begin(), w.heap.end(), worse);
  while (!w.heap.empty()) {
    std::pop_heap(w.heap.begin(), w.heap.end(), worse);
    const int index = w.heap.back();
    w.heap.pop_back();
    Workspace::Candidate& candidate = w.candidates[static_cast<std::size_t>(index)];
    const std::span<PointRay> rays(w.candidate_rays.data() + candidate.first_ray,
                                   static_cast<std::size_t>(candidate.ray_count));
    // Keep the rays whose blobs are still free.
    const auto free_end = std::stable_partition(rays.begin(), rays.end(), [&w](const PointRay& ray) {
      return w.capacity[static_cast<std::size_t>(ray.blob)] > 0;
    });
    const std::span<PointRay> free = rays.first(static_cast<std::size_t>(free_end - rays.begin()));
    if (static_cast<int>(free.size()) < options.min_rays_new) continue;
    if (free.size() < rays.size()) {
      // Lost blobs to a better point: score what is left and queue it again.
      const std::optional<TriangulatedPoint> rescored =
          TriangulateRays(rig, free, options.min_rays_new, options, /*refine=*/false);
      if (!rescored) continue;
      candidate.ray_count = rescored->ray_count;
      candidate.cost = rescored->cost;
      w.heap.push_back(index);
      std::push_heap(w.heap.begin(), w.heap.end(), worse);
      continue;
    }
    const std::optional<TriangulatedPoint> point =
        TriangulateRays(rig, rays, options.min_rays_new, options, /*refine=*/true);
    if (!point) continue;
    const std::span<const PointRay> used = rays.first(static_cast<std::size_t>(point->ray_count));
    Use(w, used, -1);
    SetPoint(w, w.accepted.size(), *point, used, -1, options.min_rays_new);
  }
}

bool HasCamera(std::span<const PointRay> rays, int camera) {
  return std::any_of(rays.begin(), rays.end(), [camera](const PointRay& ray) { return ray.camera == camera; });
}

// Each blob to the point that explains it best. A point with no ray from a
// camera takes the nearest blob there (within max_reprojection_px) when the
// blob is free, or when it serves another point whose projection lies
// farther from it and which keeps enough rays without it. Without this, a
// camera that sees two markers as one blob (the farther one hidden) gives
// that blob to whichever point was accepted first, with an error of up to
// the gate.
void ReassignBlobs(const PreparedRig& rig, const TriangulationOptions& options, Workspace& w) {
  for (std::size_t i = 0; i < w.accepted.size(); ++i) {
    for (int c = 0; c < rig.CameraCount(); ++c) {
      if (w.blobs.Begin(c) == w.blobs.End(c) || HasCamera(RaysOf(w, w.accepted[i]), c)) continue;
      double distance2_px2 = 0.0;
      const int b = NearestBlob(rig, w, c, w.accepted[i].point.p_in_world, options.max_reprojection_px,
                                /*free_only=*/false, &distance2_px2);
      if (b < 0) continue;
      const PointRay& ray = w.blobs[b].ray;
      const int other = w.capacity[static_cast<std::size_t>(b)] > 0 ? -1 : w.owner[static_cast<std::size_t>(b)];
      if (w.capacity[static_cast<std::size_t>(b)] <= 0) {
        if (other < 0 || w.blobs[b].merged) continue;  // a merged blob serving two points is theirs
        const double other_px = MeasureRay(rig, ray, w.accepted[static_cast<std::size_t>(other)].point.p_in_world)
                                    .reprojection_px;
        if (!(other_px * other_px > distance2_px2)) continue;
      }
      // This point with the blob must keep every ray...
      const Workspace::Accepted& point = w.accepted[i];
      const std::span<const PointRay> point_rays = RaysOf(w, point);
      w.scratch_rays.assign(point_rays.begin(), point_rays.end());
      w.scratch_rays.push_back(ray);
      const std::optional<TriangulatedPoint> with =
          TriangulateRays(rig, w.scratch_rays, point.min_rays, options, /*refine=*/true);
      if (!with || with->ray_count != static_cast<int>(w.scratch_rays.size())) continue;
      // ...and the other one, without it, enough of them.
      if (other >= 0) {
        const Workspace::Accepted& loser = w.accepted[static_cast<std::size_t>(other)];
        w.other_scratch_rays.clear();
        for (const PointRay& kept : RaysOf(w, loser)) {
          if (kept.blob != b) w.other_scratch_rays.push_back(kept);
        }
        const std::optional<TriangulatedPoint> without =
            TriangulateRays(rig, w.other_scratch_rays, loser.min_rays, options, /*refine=*/true);
        if (!without) continue;
        const std::span<const PointRay> kept_rays(w.other_scratch_rays);
        for (const PointRay& dropped : kept_rays.subspan(static_cast<std::size_t>(without->ray_count))) {
          ++w.capacity[static_cast<std::size_t>(dropped.blob)];
          w.owner[static_cast<std::size_t>(dropped.blob)] = -1;
        }
        SetPoint(w, static_cast<std::size_t>(other), *without,
                 kept_rays.first(static_cast<std::size_t>(without->ray_count)), loser.prediction, loser.min_rays);
      } else {
        --w.capacity[static_cast<std::size_t>(b)];
      }
      SetPoint(w, i, *with, w.scratch_rays, w.accepted[i].prediction, w.accepted[i].min_rays);
    }
  }
}

// Step 4: a point drops a ray that disagrees with the others. Two touching
// markers can make one blob that the detector does not flag as merged; it
// lies 1–2 px from either marker's projection, inside the gates, and pulls
// the point by millimetres. A ray is left out and the point solved from the
// rest; when the left-out blob then lies more than a threshold and a
// multiple of the others' RMS error from the point, the point keeps the
// rest. The blob stays used, so it seeds no ghost. Two kinds of ray are
// tried:
//  a. a suspect one, whose blob is not round (roundness below
//     kSuspectRoundness: a marker's image is a disc, two touching ones an
//     elongated blob), most off first, as long as the rest keeps the
//     point's minimum of rays: this is what decides a point of three rays,
//     which geometry alone cannot (any of the three could be the wrong one);
//  b. with four or more rays, the worst ray when it is off by more than
//     kOutlierTriggerPx, whatever its shape; after one goes, both kinds are
//     tried again.
constexpr double kSuspectRoundness = 0.8;
constexpr double kSuspectOutlierPx = 0.3;
constexpr double kOutlierTriggerPx = 0.5;
constexpr double kOutlierPx = 0.8;
constexpr double kOutlierRatio = 4.0;
constexpr double kSuspectOutlierRatio = 2.0;
constexpr double kNoiseFloorPx = 0.05;

// Point `index` without its ray `left_out`: kept (true) when that ray is then
// off by more than min_px and ratio times the rest's RMS error. The rest may
// lose further rays to the gates, as long as it keeps the point's minimum: a
// second wrong blob that passed them only because the first pulled the point
// its way (a merged blob in one camera and a stray one in another) goes with
// it. Every ray left out stays with the point.
bool LeaveOutRay(const PreparedRig& rig, const TriangulationOptions& options, Workspace& w, std::size_t index,
                 int left_out, double min_px, double ratio) {
  const Workspace::Accepted& point = w.accepted[index];
  const std::span<const PointRay> rays = RaysOf(w, point);
  w.scratch_rays.clear();
  for (int r = 0; r < point.ray_count; ++r) {
    if (r != left_out) w.scratch_rays.push_back(rays[static_cast<std::size_t>(r)]);
  }
  w.scratch_rays.push_back(rays[static_cast<std::size_t>(left_out)]);
  const std::span<PointRay> rest = std::span<PointRay>(w.scratch_rays).first(w.scratch_rays.size() - 1);
  const std::optional<TriangulatedPoint> without =
      TriangulateRays(rig, rest, point.min_rays, options, /*refine=*/true);
  if (!without) return false;
  const double left_out_px = MeasureRay(rig, w.scratch_rays.back(), without->p_in_world).reprojection_px;
  if (!(left_out_px > min_px && left_out_px > ratio * std::max(without->reprojection_rms_px, kNoiseFloorPx))) {
    return false;
  }
  const std::span<const PointRay> kept = rest.first(static_cast<std::size_t>(without->ray_count));
  const std::span<const PointRay> dropped =
      std::span<const PointRay>(w.scratch_rays).subspan(static_cast<std::size_t>(without->ray_count));
  SetPoint(w, index, *without, kept, point.prediction, point.min_rays);
  for (const PointRay& ray : dropped) {
    w.owner[static_cast<std::size_t>(ray.blob)] = static_cast<int>(index);  // still explained by this point
  }
  return true;
}

// The ray of point `index` farthest from it, among the suspect ones when
// suspect_only, and only when farther than min_px; -1 for none.
int FarthestRay(const PreparedRig& rig, const Workspace& w, std::size_t index, bool suspect_only, double min_px) {
  const Workspace::Accepted& point = w.accepted[index];
  const std::span<const PointRay> rays = RaysOf(w, point);
  int farthest = -1;
  double farthest_px = min_px;
  for (int r = 0; r < point.ray_count; ++r) {
    const PointRay& ray = rays[static_cast<std::size_t>(r)];
    if (suspect_only && !(w.blobs[ray.blob].roundness < kSuspectRoundness)) continue;
    const double error_px = MeasureRay(rig, ray, point.point.p_in_world).reprojection_px;
    if (error_px > farthest_px) {
      farthest_px = error_px;
      farthest = r;
    }
  }
  return farthest;
}

void DropOutlyingRays(const PreparedRig& rig, const TriangulationOptions& options, Workspace& w) {
  for (std::size_t i = 0; i < w.accepted.size(); ++i) {
    // Both kinds again after an outlier went: a suspect ray it outweighed
    // may now stand out.
    for (bool again = true; again;) {
      while (w.accepted[i].ray_count > std::max(w.accepted[i].min_rays, 2)) {
        const int suspect = FarthestRay(rig, w, i, /*suspect_only=*/true, 0.0);
        if (suspect < 0 || !LeaveOutRay(rig, options, w, i, suspect, kSuspectOutlierPx, kSuspectOutlierRatio)) break;
      }
      if (w.accepted[i].ray_count < 4) break;
      const int worst = FarthestRay(rig, w, i, /*suspect_only=*/false, kOutlierTriggerPx);
      again = worst >= 0 && LeaveOutRay(rig, options, w, i, worst, kOutlierPx, kOutlierRatio);
    }
  }
}

}  // namespace

FramePoints ReconstructFrame(const PreparedRig& rig, std::span<const core::CameraFrame> frames,
                             std::span<const Eigen::Vector3d> predictions_in_world,
                             const TriangulationOptions& options, FrameReconstructionWorkspace* workspace) {
  options.Check();
  FrameReconstructionWorkspace local;
  Workspace& w = (workspace != nullptr ? *workspace : local).impl();
  FramePoints out;
  w.blobs.Prepare(rig, frames, &out.stats);
  out.frame = w.blobs.Frame();
  w.blobs.BuildIndex();
  w.blobs.FullCapacity(&w.capacity);
  w.owner.assign(w.capacity.size(), -1);
  w.accepted.clear();
  w.accepted_rays.clear();
  if (!predictions_in_world.empty()) ContinuePredictions(rig, predictions_in_world, options, w);
  CollectFreeBlobs(w);
  FindCandidates(rig, options, w);
  AcceptCandidates(rig, options, w);
  ReassignBlobs(rig, options, w);
  DropOutlyingRays(rig, options, w);
  out.points.reserve(w.accepted.size());
  for (const Workspace::Accepted& point : w.accepted) {
    out.points.push_back(w.blobs.MakePoint(point.point, RaysOf(w, point), point.prediction));
    ++(point.prediction >= 0 ? out.stats.predicted_points : out.stats.new_points);
  }
  out.stats.unused_centroids = w.blobs.CountUnused(w.capacity);
  return out;
}

}  // namespace opticap::triangulate
