#pragma once
// One 3D point from its rays: linear triangulation (DLT), Gauss-Newton
// refinement of the reprojection error with the full camera model, and the
// gates of TriangulationOptions applied ray by ray.

#include <optional>
#include <span>

#include <Eigen/Core>

#include "opticap/triangulate/prepared_rig.h"
#include "opticap/triangulate/triangulation_options.h"

namespace opticap::triangulate {

// A blob seen by one camera of a PreparedRig, as a ray.
struct PointRay {
  int camera = -1;
  int blob = -1;  // the caller's index of the blob; carried along, not used here
  Eigen::Vector2d pixel_px = Eigen::Vector2d::Zero();    // the measured centroid
  Eigen::Vector2d normalized = Eigen::Vector2d::Zero();  // undistorted, (x/z, y/z) in the camera frame
  Eigen::Vector3d direction_in_world = Eigen::Vector3d::UnitZ();  // unit, from the camera centre
};

// Linear triangulation: the point minimising the algebraic errors
// z_c (n − π(p_in_cam)) of all rays, each pair of equations scaled to unit
// coefficient norm and the world shifted to the rays' mean camera centre for
// conditioning (the inhomogeneous DLT; points at infinity are of no use
// here). Exact for exact rays. std::nullopt when fewer than two rays or the
// system is singular (parallel rays).
std::optional<Eigen::Vector3d> TriangulateDlt(const PreparedRig& rig, std::span<const PointRay> rays);

// Gauss-Newton on Σ |PixelFromWorld(p) − pixel_px|² over the rays, from
// `initial`, with the analytic Jacobian of the full camera model (distortion
// included), so the result is the maximum-likelihood point under isotropic
// pixel noise; a step that does not lower the cost is halved. Stops after
// max_iterations or once a step is below a nanometre.
Eigen::Vector3d RefinePoint(const PreparedRig& rig, std::span<const PointRay> rays, const Eigen::Vector3d& initial,
                            int max_iterations);

struct RayError {
  double ray_distance_m = 0.0;  // perpendicular distance of the point from the ray
  // Distance of the point's projection from the blob; +∞ when the point is
  // not in front of the camera (or outside its model's domain).
  double reprojection_px = 0.0;
};
RayError MeasureRay(const PreparedRig& rig, const PointRay& ray, const Eigen::Vector3d& p_in_world);
// Whether a ray's errors are within max_ray_distance_m and max_reprojection_px.
bool WithinGates(const RayError& error, const TriangulationOptions& options);

// Whether two of the rays are at least min_angle_rad from parallel as lines.
bool HasRayAngle(std::span<const PointRay> rays, double min_angle_rad);

struct TriangulatedPoint {
  Eigen::Vector3d p_in_world = Eigen::Vector3d::Zero();
  double residual_m = 0.0;           // RMS ray distance
  double reprojection_rms_px = 0.0;  // RMS reprojection error
  // Sum over the rays of (ray distance / max_ray_distance_m)² +
  // (reprojection / max_reprojection_px)², divided by the ray count: how
  // well the rays agree, in units of the gates (0 is perfect).
  double cost = 0.0;
  int ray_count = 0;                 // the first ray_count rays were used
};

// Triangulates (DLT, then RefinePoint when `refine`) and applies the gates:
// while a ray fails max_ray_distance_m or max_reprojection_px, the worst one
// (relative to its gate) is moved behind the others and the point is solved
// again. std::nullopt when fewer than min_rays rays remain, when they have
// no two rays min_ray_angle_deg apart, or the system is singular. `rays` is
// reordered: the rays used first.
std::optional<TriangulatedPoint> TriangulateRays(const PreparedRig& rig, std::span<PointRay> rays, int min_rays,
                                                 const TriangulationOptions& options, bool refine);

}  // namespace opticap::triangulate
