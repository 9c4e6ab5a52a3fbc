#include "opticap/triangulate/point_triangulation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace opticap::triangulate {
namespace {

// The Gauss-Newton system at p: JᵀJ, Jᵀr and |r|² over all rays, r the
// pixel errors; false when p leaves a camera's front (or model domain).
struct NormalEquations {
  Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
  Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
  double cost = 0.0;
};

bool Linearize(const PreparedRig& rig, std::span<const PointRay> rays, const Eigen::Vector3d& p_in_world,
               NormalEquations* equations) {
  *equations = {};
  for (const PointRay& ray : rays) {
    Eigen::Vector2d pixel;
    Eigen::Matrix<double, 2, 3> jacobian;
    if (!rig.Camera(ray.camera).PixelFromWorld(p_in_world, &pixel, &jacobian)) return false;
    const Eigen::Vector2d residual = pixel - ray.pixel_px;
    equations->jtj.noalias() += jacobian.transpose() * jacobian;
    equations->jtr.noalias() += jacobian.transpose() * residual;
    equations->cost += residual.squaredNorm();
  }
  return true;
}

}  // namespace

std::optional<Eigen::Vector3d> TriangulateDlt(const PreparedRig& rig, std::span<const PointRay> rays) {
  if (rays.size() < 2) return std::nullopt;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  for (const PointRay& ray : rays) origin += rig.Camera(ray.camera).centre_in_world;
  origin /= static_cast<double>(rays.size());
  // With p = origin + q, camera c sees p_in_cam = R q + (t + R origin). The
  // equations x·z − X = 0 and y·z − Y = 0 read a·q = b per row.
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (const PointRay& ray : rays) {
    const PreparedCamera& camera = rig.Camera(ray.camera);
    const Eigen::Matrix3d& r = camera.cam_from_world_rotation;
    const Eigen::Vector3d t = camera.cam_from_world_translation + r * origin;
    for (int axis = 0; axis < 2; ++axis) {
      const double n = ray.normalized[axis];
      Eigen::Vector3d a = n * r.row(2).transpose() - r.row(axis).transpose();
      double b = t[axis] - n * t.z();
      const double scale = 1.0 / a.norm();
      a *= scale;
      b *= scale;
      normal.noalias() += a * a.transpose();
      rhs += a * b;
    }
  }
  // Singular when the rays are (nearly) parallel: compare the determinant
  // with the cube of the mean eigenvalue.
  const double mean_eigenvalue = normal.trace() / 3.0;
  const double determinant = normal.determinant();
  if (!(determinant > 1e-14 * mean_eigenvalue * mean_eigenvalue * mean_eigenvalue)) return std::nullopt;
  const Eigen::Vector3d q = normal.ldlt().solve(rhs);
  if (!q.allFinite()) return std::nullopt;
  return origin + q;
}

Eigen::Vector3d RefinePoint(const PreparedRig& rig, std::span<const PointRay> rays, const Eigen::Vector3d& initial,
                            int max_iterations) {
  Eigen::Vector3d p = initial;
  NormalEquations at_p;
  if (!Linearize(rig, rays, p, &at_p)) return p;
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    Eigen::Vector3d step = -at_p.jtj.ldlt().solve(at_p.jtr);
    if (!step.allFinite()) break;
    if (step.squaredNorm() < 1e-18) {  // below a nanometre: converged
      p += step;
      break;
    }
    // The system at the trial point serves the next iteration when the step
    // is taken, so each iteration projects the rays once.
    double moved_m = -1.0;
    for (int halving = 0; halving < 10; ++halving) {
      NormalEquations at_trial;
      if (Linearize(rig, rays, p + step, &at_trial) && at_trial.cost <= at_p.cost) {
        p += step;
        at_p = at_trial;
        moved_m = step.norm();
        break;
      }
      step *= 0.5;
    }
    if (moved_m < 1e-9) break;  // converged, or no step lowers the cost
  }
  return p;
}

RayError MeasureRay(const PreparedRig& rig, const PointRay& ray, const Eigen::Vector3d& p_in_world) {
  const PreparedCamera& camera = rig.Camera(ray.camera);
  RayError error;
  error.ray_distance_m = (p_in_world - camera.centre_in_world).cross(ray.direction_in_world).norm();
  Eigen::Vector2d pixel;
  error.reprojection_px = camera.PixelFromWorld(p_in_world, &pixel) ? (pixel - ray.pixel_px).norm()
                                                                     : std::numeric_limits<double>::infinity();
  return error;
}

bool WithinGates(const RayError& error, const TriangulationOptions& options) {
  return error.ray_distance_m <= options.max_ray_distance_m && error.reprojection_px <= options.max_reprojection_px;
}

bool HasRayAngle(std::span<const PointRay> rays, double min_angle_rad) {
  const double min_sine = std::sin(min_angle_rad);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    for (std::size_t j = i + 1; j < rays.size(); ++j) {
      if (rays[i].direction_in_world.cross(rays[j].direction_in_world).norm() >= min_sine) return true;
    }
  }
  return false;
}

std::optional<TriangulatedPoint> TriangulateRays(const PreparedRig& rig, std::span<PointRay> rays, int min_rays,
                                                 const TriangulationOptions& options, bool refine) {
  const double min_angle_rad = options.min_ray_angle_deg * std::numbers::pi / 180.0;
  std::size_t count = rays.size();
  while (count >= static_cast<std::size_t>(std::max(min_rays, 2))) {
    const std::span<PointRay> used = rays.first(count);
    if (!HasRayAngle(used, min_angle_rad)) return std::nullopt;
    std::optional<Eigen::Vector3d> p = TriangulateDlt(rig, used);
    if (!p) return std::nullopt;
    if (refine) p = RefinePoint(rig, used, *p, options.max_refinement_iterations);
    TriangulatedPoint point;
    point.p_in_world = *p;
    point.ray_count = static_cast<int>(count);
    double worst_excess = 1.0;
    std::size_t worst = count;
    double distance2 = 0.0, reprojection2 = 0.0;
    for (std::size_t i = 0; i < count; ++i) {
      const RayError error = MeasureRay(rig, used[i], *p);
      const double distance_ratio = error.ray_distance_m / options.max_ray_distance_m;
      const double reprojection_ratio = error.reprojection_px / options.max_reprojection_px;
      const double excess = std::max(distance_ratio, reprojection_ratio);
      if (excess > worst_excess) {
        worst_excess = excess;
        worst = i;
      }
      distance2 += error.ray_distance_m * error.ray_distance_m;
      reprojection2 += error.reprojection_px * error.reprojection_px;
      point.cost += distance_ratio * distance_ratio + reprojection_ratio * reprojection_ratio;
    }
    if (worst == count) {
      const double n = static_cast<double>(count);
      point.residual_m = std::sqrt(distance2 / n);
      point.reprojection_rms_px = std::sqrt(reprojection2 / n);
      point.cost /= n;
      return point;
    }
    std::swap(rays[worst], rays[count - 1]);
    --count;
  }
  return std::nullopt;
}

}  // namespace opticap::triangulate
