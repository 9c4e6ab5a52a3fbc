#pragma once
// Options of one frame's reconstruction (reconstruct_frame.h): the gates that
// decide which 2D blobs belong to one 3D point.
//
// The defaults follow from the default rig (fx ≈ 1200 px, markers 3–6 m from
// the cameras) and the detector's centroid noise (~0.03 px, a few tenths of a
// pixel for partly hidden blobs): 1 px there is 2.5–5 mm in space, so a
// correct ray passes within ~0.1–0.3 mm of its point and reprojects within a
// few tenths of a pixel, while the gates below leave room for the worst
// blobs and are still much smaller than the spacing of markers on a body
// (≥ 20 mm, i.e. ≥ 4 px).

namespace opticap::triangulate {

struct TriangulationOptions {
  // Every ray of a point passes within this distance of it (perpendicular
  // distance from the ray through the camera centre and the undistorted blob).
  double max_ray_distance_m = 0.005;
  // Every blob of a point lies within this distance of the point's
  // projection (full camera model, distortion included).
  double max_reprojection_px = 2.0;
  // A pair of blobs seeds a candidate only when the second lies within this
  // distance of the first one's epipolar line (measured on the undistorted
  // image plane of the second camera, scaled by its fx).
  double epipolar_gate_px = 2.0;
  // A point found without a prediction needs this many rays (cameras)...
  int min_rays_new = 3;
  // ...and a point continuing a prediction this many.
  int min_rays_continue = 2;
  // A prediction claims, in each camera, the nearest free blob within this
  // distance of its projection.
  double prediction_radius_px = 6.0;
  // The rays of a point must include two at least this far from parallel
  // (as lines); below it the depth along the rays is ill-defined.
  double min_ray_angle_deg = 2.0;
  // Gauss-Newton iterations of the final refinement (it stops earlier once
  // a step moves the point by less than a nanometre).
  int max_refinement_iterations = 10;

  // Throws core::Error naming the first option out of range.
  void Check() const;
};

}  // namespace opticap::triangulate
