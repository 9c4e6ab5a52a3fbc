#pragma once
// Correspondence and triangulation of one frame: unlabelled 2D blobs of all
// cameras to 3D points, without labels. docs/triangulation.md describes the
// algorithm; in short:
//  1. predictions first: each prediction (where a live track expects a
//     marker) claims in each camera the nearest free blob within
//     prediction_radius_px of its projection; the claimed rays are
//     triangulated, rays failing the gates dropped, and the point kept with
//     at least min_rays_continue rays. A track thus survives with two
//     cameras and wins its blobs before any ghost can take them.
//  2. the remaining blobs: for each camera pair, blob pairs within
//     epipolar_gate_px of each other's epipolar line seed a candidate; the
//     seed point is projected into the other cameras, which add their
//     nearest free blob within max_reprojection_px; a candidate needs
//     min_rays_new rays within the gates. Candidates are accepted greedily,
//     most rays first, then lowest cost (ray distance and reprojection error
//     in units of their gates); a candidate that lost blobs to an accepted
//     point is re-scored with the rest.
//  3. each blob to the point that explains it best: a point without a ray
//     from a camera takes the blob nearest its projection there when that
//     blob is free or fits it better than the point using it (which must
//     keep enough rays).
//  4. a point leaves out a ray that, judged against the point solved from
//     the others, is off by too much (a blob of two touching markers the
//     detector did not flag): first a ray whose blob is elongated
//     (roundness < 0.8) when off by more than 0.3 px and twice the others'
//     RMS error, while the point keeps more than its minimum of rays (this
//     decides points of three rays); then, with four or more rays, the
//     worst ray, whatever its shape, when off by more than 0.8 px and four
//     times their RMS error, and then both kinds again. The point solved
//     without the ray may lose further rays to the gates (keeping its
//     minimum): a second wrong blob the first one held within them goes
//     too. Left-out blobs stay with the point (they seed no ghost).
// Each blob serves one point, a blob flagged merged (two touching markers)
// two. Every point is refined by Gauss-Newton on the reprojection error with
// the full camera model (point_triangulation.h).

#include <memory>
#include <span>

#include <Eigen/Core>

#include "opticap/core/observation.h"
#include "opticap/triangulate/frame_points.h"
#include "opticap/triangulate/prepared_rig.h"
#include "opticap/triangulate/triangulation_options.h"

namespace opticap::triangulate {

// Scratch memory of ReconstructFrame, kept between frames so that a take is
// reconstructed without allocating per frame (apart from the output). One
// per thread.
class FrameReconstructionWorkspace {
 public:
  FrameReconstructionWorkspace();
  ~FrameReconstructionWorkspace();
  FrameReconstructionWorkspace(FrameReconstructionWorkspace&&) noexcept;
  FrameReconstructionWorkspace& operator=(FrameReconstructionWorkspace&&) noexcept;

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// frames: one per rig camera, in rig order (frames[i].camera == CameraId(i)).
// Dropped cameras contribute nothing; centroids that are not finite, lie
// outside the image or have no ray are skipped and counted in the result's
// stats. predictions_in_world may be empty; FramePoint::prediction indexes
// it. Points continuing predictions come first, in prediction order.
// Throws core::Error when the options are invalid or the frames do not fit
// the rig (count, order, differing frame indices).
FramePoints ReconstructFrame(const PreparedRig& rig, std::span<const core::CameraFrame> frames,
                             std::span<const Eigen::Vector3d> predictions_in_world,
                             const TriangulationOptions& options,
                             FrameReconstructionWorkspace* workspace = nullptr);

}  // namespace opticap::triangulate
