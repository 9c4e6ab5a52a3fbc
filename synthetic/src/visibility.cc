#include "opticap/synthetic/visibility.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "opticap/core/error.h"
#include "ray_reach.h"

namespace opticap::synthetic {
namespace {


// Squared distance between the point p and the segment a–b.
double SquaredDistanceToSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double length2 = ab.squaredNorm();
  const double t = length2 > 0.0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).squaredNorm();
}

// Squared distance between the segments p0–p1 and q0–q1: minimise
// |p0 + s u - q0 - t v|² over s, t in [0, 1]. The unconstrained minimum in s
// is clamped, t follows from it and is clamped, and s is recomputed from
// the clamped t (exact for convex quadratics over a box when done in this
// order, since each step solves one variable's bounded problem).
double SquaredSegmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                              const Eigen::Vector3d& q1) {
  const Eigen::Vector3d u = p1 - p0;
  const Eigen::Vector3d v = q1 - q0;
  const Eigen::Vector3d w = p0 - q0;
  const double uu = u.squaredNorm();
  const double vv = v.squaredNorm();
  const double uv = u.dot(v);
  const double uw = u.dot(w);
  const double vw = v.dot(w);
  if (uu <= 1e-24) return SquaredDistanceToSegment(p0, q0, q1);
  if (vv <= 1e-24) return SquaredDistanceToSegment(q0, p0, p1);
  const double denominator = uu * vv - uv * uv;  // >= 0; 0 when parallel
  double s = denominator > 1e-18 * uu * vv ? std::clamp((uv * vw - vv * uw) / denominator, 0.0, 1.0) : 0.0;
  double t = (uv * s + vw) / vv;
  if (t < 0.0) {
    t = 0.0;
    s = std::clamp(-uw / uu, 0.0, 1.0);
  } else if (t > 1.0) {
    t = 1.0;
    s = std::clamp((uv - uw) / uu, 0.0, 1.0);
  }
  return (w + s * u - t * v).squaredNorm();
}

// Area of the intersection of two discs of radii r1 and r2 whose centres
// are `gap` apart.
double DiscOverlapArea(double r1, double r2, double gap) {
  if (gap >= r1 + r2) return 0.0;
  if (gap <= std::abs(r1 - r2)) return std::numbers::pi * std::min(r1, r2) * std::min(r1, r2);
  const double a1 = std::acos(std::clamp((gap * gap + r1 * r1 - r2 * r2) / (2.0 * gap * r1), -1.0, 1.0));
  const double a2 = std::acos(std::clamp((gap * gap + r2 * r2 - r1 * r1) / (2.0 * gap * r2), -1.0, 1.0));
  const double kite = std::sqrt(std::max(0.0, (-gap + r1 + r2) * (gap + r1 - r2) * (gap - r1 + r2) * (gap + r1 + r2)));
  return r1 * r1 * a1 + r2 * r2 * a2 - 0.5 * kite;
}

struct SightLine {
  Eigen::Vector3d direction;  // unit, camera frame
  double distance_m = 0.0;
  double angular_radius = 0.0;
  bool in_front = false;
};

// The fraction of marker i's image covered by the discs of `occluders`
// (angular discs, in the plane tangent to i's direction).
double CoveredFraction(const SightLine& target, std::span<const SightLine* const> occluders) {
  const Eigen::Vector3d& c = target.direction;
  const Eigen::Vector3d helper = std::abs(c.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d e1 = (helper - helper.dot(c) * c).normalized();
  const Eigen::Vector3d e2 = c.cross(e1);
  auto offset_of = [&](const SightLine& other) -> Eigen::Vector2d {
    const double depth = other.direction.dot(c);
    return Eigen::Vector2d(other.direction.dot(e1), other.direction.dot(e2)) / depth;
  };
  const double r = target.angular_radius;
  if (occluders.size() == 1) {
    const double gap = offset_of(*occluders[0]).norm();
    return DiscOverlapArea(r, occluders[0]->angular_radius, gap) / (std::numbers::pi * r * r);
  }
  // Several occluders: count points of a sunflower pattern over the disc.
  constexpr int kPoints = 256;
  constexpr double kGoldenAngle = 2.39996322972865332;
  std::vector<Eigen::Vector2d> centres;
  for (const SightLine* occluder : occluders) centres.push_back(offset_of(*occluder));
  int covered = 0;
  for (int k = 0; k < kPoints; ++k) {
    const double radius = r * std::sqrt((k + 0.5) / kPoints);
    const Eigen::Vector2d point(radius * std::cos(k * kGoldenAngle), radius * std::sin(k * kGoldenAngle));
    for (std::size_t j = 0; j < occluders.size(); ++j) {
      if ((point - centres[j]).squaredNorm() < occluders[j]->angular_radius * occluders[j]->angular_radius) {
        ++covered;
        break;
      }
    }
  }
  return static_cast<double>(covered) / kPoints;
}

}  // namespace

std::string_view ToString(MarkerVisibility visibility) {
  switch (visibility) {
    case MarkerVisibility::kVisible: return "visible";
    case MarkerVisibility::kBehindCamera: return "behind_camera";
    case MarkerVisibility::kOutsideImage: return "outside_image";
    case MarkerVisibility::kOccludedByBody: return "occluded_by_body";
    case MarkerVisibility::kOccludedByMarker: return "occluded_by_marker";
  }
  return "unknown";
}

void VisibilityOptions::Check() const {
  if (!(image_margin_px >= 0.0 && image_margin_px < 1e4)) {
    throw core::Error("visibility options: image_margin_px = " + std::to_string(image_margin_px) +
                      " is not in [0, 1e4)");
  }
  if (!(marker_occlusion_fraction >= 0.0 && marker_occlusion_fraction <= 1.0)) {
    throw core::Error("visibility options: marker_occlusion_fraction = " +
                      std::to_string(marker_occlusion_fraction) + " is not in [0, 1]");
  }
}

std::vector<MarkerVisibility> ComputeVisibility(const core::Camera& camera, std::span<const MarkerSphere> markers,
                                                std::span<const Capsule> capsules, const VisibilityOptions& options) {
  options.Check();
  const std::size_t n = markers.size();
  std::vector<MarkerVisibility> result(n, MarkerVisibility::kVisible);
  std::vector<SightLine> lines(n);

  // Rays beyond this radius off axis (normalised, undistorted) are not
  // trusted to project into the image.
  const double reach = MaxRayReach(camera);
  const double reach2 = reach * reach;
  // The image's edges (pixel centres at integers) and the margin inside them.
  const double m = options.image_margin_px;
  const double w = camera.image_size.width_px - 0.5;
  const double h = camera.image_size.height_px - 0.5;

  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p_in_cam = camera.cam_from_world * markers[i].p_in_world;
    SightLine& line = lines[i];
    line.distance_m = p_in_cam.norm();
    line.in_front = p_in_cam.z() > 0.0;
    if (!line.in_front) {
      result[i] = MarkerVisibility::kBehindCamera;
      continue;
    }
    line.direction = p_in_cam / line.distance_m;
    line.angular_radius = std::asin(std::min(1.0, markers[i].radius_m / line.distance_m));
    const Eigen::Vector2d normalised(p_in_cam.x() / p_in_cam.z(), p_in_cam.y() / p_in_cam.z());
    if (normalised.squaredNorm() > reach2) {
      result[i] = MarkerVisibility::kOutsideImage;
      continue;
    }
    const Eigen::Vector2d pixel = camera.PixelFromCamera(p_in_cam);
    if (!(pixel.x() >= -0.5 + m && pixel.y() >= -0.5 + m && pixel.x() <= w - m && pixel.y() <= h - m)) {
      result[i] = MarkerVisibility::kOutsideImage;
    }
  }

  if (options.body_occlusion && !capsules.empty()) {
    const Eigen::Vector3d centre_in_world = camera.CentreInWorld();
    // Bounding spheres of the capsules, for a cheap rejection.
    std::vector<Eigen::Vector3d> middles(capsules.size());
    std::vector<double> bounds2(capsules.size());
    for (std::size_t k = 0; k < capsules.size(); ++k) {
      middles[k] = 0.5 * (capsules[k].a_in_world + capsules[k].b_in_world);
      const double bound = 0.5 * (capsules[k].b_in_world - capsules[k].a_in_world).norm() + capsules[k].radius_m;
      bounds2[k] = bound * bound;
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (result[i] != MarkerVisibility::kVisible) continue;
      const Eigen::Vector3d to_marker = markers[i].p_in_world - centre_in_world;
      const double length = to_marker.norm();
      if (!(length > markers[i].radius_m)) continue;
      const Eigen::Vector3d end = centre_in_world + to_marker * ((length - markers[i].radius_m) / length);
      for (std::size_t k = 0; k < capsules.size(); ++k) {
        if (SquaredDistanceToSegment(middles[k], centre_in_world, end) >= bounds2[k]) continue;
        const double radius = capsules[k].radius_m;
        if (SquaredSegmentDistance(centre_in_world, end, capsules[k].a_in_world, capsules[k].b_in_world) <
            radius * radius) {
          result[i] = MarkerVisibility::kOccludedByBody;
          break;
        }
      }
    }
  }

  if (options.marker_occlusion) {
    std::vector<const SightLine*> occluders;
    for (std::size_t i = 0; i < n; ++i) {
      if (result[i] != MarkerVisibility::kVisible) continue;
      occluders.clear();
      const SightLine& target = lines[i];
      for (std::size_t j = 0; j < n; ++j) {
        const SightLine& other = lines[j];
        if (j == i || !other.in_front) continue;
        if (other.distance_m > target.distance_m || (other.distance_m == target.distance_m && j > i)) continue;
        // Angular gap from the chord between the unit directions (the gap
        // is small whenever the discs can meet).
        const double chord = (other.direction - target.direction).norm();
        const double gap = 2.0 * std::asin(std::min(1.0, 0.5 * chord));
        if (gap < target.angular_radius + other.angular_radius) occluders.push_back(&other);
      }
      if (!occluders.empty() && CoveredFraction(target, occluders) > options.marker_occlusion_fraction) {
        result[i] = MarkerVisibility::kOccludedByMarker;
      }
    }
  }
  return result;
}

}  // namespace opticap::synthetic
