#include "opticap/calib/floor_calibration.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <utility>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "opticap/core/error.h"
#include "point_views.h"

namespace opticap::calib {
namespace floor_calibration_internal {

struct PreparedCamera {
  Eigen::Matrix3d rotation;  // cam_from_rig
  Eigen::Vector3d translation;
  double focal_px = 1.0;
};

struct Ray {
  int camera = 0;
  Eigen::Vector2d normalized;
};

Eigen::Vector3d TriangulateRays(const std::vector<PreparedCamera>& cameras, const std::vector<Ray>& rays) {
  std::vector<internal::PointView> views;
  views.reserve(rays.size());
  for (const Ray& ray : rays) {
    const PreparedCamera& camera = cameras[ray.camera];
    views.push_back({camera.rotation, camera.translation, ray.normalized, camera.focal_px});
  }
  return internal::TriangulatePointViews(views);
}

// Reprojection distance in (focal-scaled) pixels of an undistorted image;
// infinite behind the camera.
double ReprojectionPx(const PreparedCamera& camera, const Eigen::Vector3d& p_in_rig,
                      const Eigen::Vector2d& normalized) {
  const Eigen::Vector3d q = camera.rotation * p_in_rig + camera.translation;
  if (!(q.z() > 1e-9)) return std::numeric_limits<double>::infinity();
  return camera.focal_px * (q.head<2>() / q.z() - normalized).norm();
}

struct FramePoint {
  Eigen::Vector3d p_in_rig;
  int cameras = 0;
};

struct Cluster {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int count = 0;
  std::int64_t last_frame = std::numeric_limits<std::int64_t>::min();
  Eigen::Vector3d Mean() const { return sum / count; }
};

}  // namespace floor_calibration_internal

void FloorCalibrationOptions::Check() const {
  auto fail = [](const std::string& what) { throw core::Error("floor calibration: " + what); };
  if (!(match_distance_px > 0.0)) fail("match_distance_px must be positive");
  if (min_cameras < 2) fail("min_cameras must be at least 2");
  if (!(cluster_radius_m > 0.0)) fail("cluster_radius_m must be positive");
  if (!(min_frame_fraction > 0.0 && min_frame_fraction <= 1.0)) fail("min_frame_fraction must be in (0, 1]");
  if (!(distance_tolerance_m > 0.0)) fail("distance_tolerance_m must be positive");
}

core::Rigid3 FitRigid(std::span<const Eigen::Vector3d> points_in_a, std::span<const Eigen::Vector3d> points_in_b) {
  if (points_in_a.size() != points_in_b.size() || points_in_a.size() < 3) {
    throw core::Error("rigid fit: needs at least three point pairs");
  }
  const double n = static_cast<double>(points_in_a.size());
  Eigen::Vector3d mean_a = Eigen::Vector3d::Zero(), mean_b = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < points_in_a.size(); ++i) {
    mean_a += points_in_a[i];
    mean_b += points_in_b[i];
  }
  mean_a /= n;
  mean_b /= n;
  Eigen::Matrix3d cross = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < points_in_a.size(); ++i)
    cross += (points_in_b[i] - mean_b) * (points_in_a[i] - mean_a).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cross, Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (svd.singularValues()[1] < 1e-12 * std::max(1.0, svd.singularValues()[0])) {
    throw core::Error("rigid fit: the points lie on one line");
  }
  Eigen::Matrix3d sign = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) sign(2, 2) = -1.0;
  const Eigen::Matrix3d rotation = svd.matrixU() * sign * svd.matrixV().transpose();
  return {Eigen::Quaterniond(rotation).normalized(), mean_b - rotation * mean_a};
}

namespace floor_calibration_internal {

FloorCalibrationReport CalibrateFloorImpl(std::span<const core::Camera> cameras_in_rig,
                                          const core::CalibrationLFrame& lframe,
                                          std::span<const core::CameraFrame> frames,
                                          const FloorCalibrationOptions& options) {
  lframe.Check();
  options.Check();
  std::map<core::CameraId, int> index_of_id;
  std::vector<PreparedCamera> prepared;
  for (int i = 0; i < static_cast<int>(cameras_in_rig.size()); ++i) {
    const core::Camera& camera = cameras_in_rig[i];
    if (!index_of_id.emplace(camera.id, i).second) {
      throw core::Error("floor calibration: camera id " + std::to_string(camera.id.value()) + " given twice");
    }
    prepared.push_back({camera.cam_from_world.RotationMatrix(), camera.cam_from_world.translation,
                        0.5 * (camera.intrinsics.fx_px + camera.intrinsics.fy_px)});
  }
  // Rays per frame and camera, frames in order.
  std::map<std::int64_t, std::map<int, std::vector<Eigen::Vector2d>>> rays_of_frame;
  for (const core::CameraFrame& frame : frames) {
    const auto found = index_of_id.find(frame.camera);
    if (found == index_of_id.end()) {
      throw core::Error("floor calibration: frame " + std::to_string(frame.frame) + " is of camera id " +
                        std::to_string(frame.camera.value()) + ", which is not among the cameras given");
    }
    if (frame.dropped) continue;
    std::vector<Eigen::Vector2d>& rays = rays_of_frame[frame.frame][found->second];
    for (const core::Centroid& centroid : frame.centroids) {
      if (centroid.position_px.allFinite())
        rays.push_back(cameras_in_rig[found->second].RayInCamera(centroid.position_px).head<2>());
    }
  }

  std::vector<Cluster> clusters;
  int frames_with_data = 0;
  for (const auto& [frame_number, per_camera] : rays_of_frame) {
    ++frames_with_data;
    std::vector<int> camera_list;
    for (const auto& [camera, rays] : per_camera) camera_list.push_back(camera);
    std::vector<FramePoint> points;
    for (std::size_t ci = 0; ci < camera_list.size(); ++ci) {
      for (std::size_t cj = ci + 1; cj < camera_list.size(); ++cj) {
        const int i = camera_list[ci];
        const int j = camera_list[cj];
        // cam_j_from_cam_i, and the essential matrix x_jᵀ E x_i = 0.
        const Eigen::Matrix3d rotation = prepared[j].rotation * prepared[i].rotation.transpose();
        const Eigen::Vector3d translation = prepared[j].translation - rotation * prepared[i].translation;
        Eigen::Matrix3d skew;
        skew << 0, -translation.z(), translation.y(), translation.z(), 0, -translation.x(), -translation.y(),
            translation.x(), 0;
        const Eigen::Matrix3d essential = skew * rotation;
        for (const Eigen::Vector2d& a : per_camera.at(i)) {
          const Eigen::Vector3d line = essential * a.homogeneous();
          const double line_norm = line.head<2>().norm();
          for (const Eigen::Vector2d& b : per_camera.at(j)) {
            const double epipolar_px = prepared[j].focal_px * std::abs(line.dot(b.homogeneous())) / line_norm;
            if (!(epipolar_px <= options.match_distance_px)) continue;
            std::vector<Ray> rays{{i, a}, {j, b}};
            Eigen::Vector3d p = TriangulateRays(prepared, rays);
            if (!(ReprojectionPx(prepared[i], p, a) <= options.match_distance_px) ||
                !(ReprojectionPx(prepared[j], p, b) <= options.match_distance_px)) {
              continue;
            }
            for (int k : camera_list) {
              if (k == i || k == j) continue;
              double best = options.match_distance_px;
              const Eigen::Vector2d* best_ray = nullptr;
              for (const Eigen::Vector2d& c : per_camera.at(k)) {
                const double distance = ReprojectionPx(prepared[k], p, c);
                if (distance <= best) {
                  best = distance;
                  best_ray = &c;
                }
              }
              if (best_ray != nullptr) rays.push_back({k, *best_ray});
            }
            if (static_cast<int>(rays.size()) < options.min_cameras) continue;
            p = TriangulateRays(prepared, rays);
            bool consistent = true;
            for (const Ray& ray : rays)
              consistent =
                  consistent && ReprojectionPx(prepared[ray.camera], p, ray.normalized) <= options.match_distance_px;
            if (!consistent) continue;
            bool merged = false;
            for (FramePoint& point : points) {
              if ((point.p_in_rig - p).norm() < options.cluster_radius_m) {
                if (static_cast<int>(rays.size()) > point.cameras) point = {p, static_cast<int>(rays.size())};
                merged = true;
                break;
              }
            }
            if (!merged) points.push_back({p, static_cast<int>(rays.size())});
          }
        }
      }
    }
    for (const FramePoint& point : points) {
      int nearest = -1;
      double nearest_distance = options.cluster_radius_m;
      for (int c = 0; c < static_cast<int>(clusters.size()); ++c) {
        if (clusters[c].last_frame == frame_number) continue;
        const double distance = (clusters[c].Mean() - point.p_in_rig).norm();
        if (distance < nearest_distance) {
          nearest_distance = distance;
          nearest = c;
        }
      }
      if (nearest < 0) {
        clusters.emplace_back();
        nearest = static_cast<int>(clusters.size()) - 1;
      }
      clusters[nearest].sum += point.p_in_rig;
      ++clusters[nearest].count;
      clusters[nearest].last_frame = frame_number;
    }
  }
  std::vector<int> candidates;
  for (int c = 0; c < static_cast<int>(clusters.size()); ++c) {
    if (clusters[c].count >= options.min_frame_fraction * frames_with_data) candidates.push_back(c);
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [&](int a, int b) { return clusters[a].count > clusters[b].count; });
  if (candidates.size() > 12) candidates.resize(12);
  const int marker_count = lframe.MarkerCount();
  if (static_cast<int>(candidates.size()) < marker_count) {
    throw core::Error("floor calibration: found " + std::to_string(candidates.size()) + " steady markers in " +
                      std::to_string(frames_with_data) + " frames, the L-frame has " + std::to_string(marker_count) +
                      "; check that at least " + std::to_string(options.min_cameras) +
                      " cameras see every L-frame marker and that the L-frame lies still");
  }

  // Assignment of candidates to the L-frame's markers by their distances.
  std::vector<int> assignment(marker_count, -1), best_assignment;
  std::vector<bool> used(candidates.size(), false);
  double best_score = std::numeric_limits<double>::infinity();
  int matches = 0;
  const std::function<void(int, double)> search = [&](int marker, double score) {
    if (score > options.distance_tolerance_m) return;
    if (marker == marker_count) {
      ++matches;
      if (score < best_score) {
        best_score = score;
        best_assignment = assignment;
      }
      return;
    }
    for (int c = 0; c < static_cast<int>(candidates.size()); ++c) {
      if (used[c]) continue;
      double worst = score;
      const Eigen::Vector3d p = clusters[candidates[c]].Mean();
      for (int other = 0; other < marker; ++other) {
        const double measured = (clusters[candidates[assignment[other]]].Mean() - p).norm();
        const double known = (lframe.p_in_lframe[other] - lframe.p_in_lframe[marker]).norm();
        worst = std::max(worst, std::abs(measured - known));
      }
      used[c] = true;
      assignment[marker] = c;
      search(marker + 1, worst);
      used[c] = false;
    }
  };
  search(0, 0.0);
  if (matches == 0) {
    throw core::Error("floor calibration: no " + std::to_string(marker_count) + " of the " +
                      std::to_string(candidates.size()) + " steady markers have the L-frame's distances (within " +
                      std::to_string(options.distance_tolerance_m * 1e3) + " mm); check the L-frame's description");
  }
  if (matches > 1) {
    throw core::Error("floor calibration: " + std::to_string(matches) +
                      " sets of markers have the L-frame's distances; remove other markers from the floor");
  }
  FloorCalibrationReport report;
  report.frames_used = frames_with_data;
  for (int marker = 0; marker < marker_count; ++marker) {
    const Cluster& cluster = clusters[candidates[best_assignment[marker]]];
    report.markers_in_rig.push_back(cluster.Mean());
    report.marker_frames.push_back(cluster.count);
  }
  report.lframe_from_rig = FitRigid(report.markers_in_rig, lframe.p_in_lframe);
  double squared = 0.0;
  for (int marker = 0; marker < marker_count; ++marker) {
    squared += (report.lframe_from_rig * report.markers_in_rig[marker] - lframe.p_in_lframe[marker]).squaredNorm();
  }
  report.fit_rms_mm = 1e3 * std::sqrt(squared / marker_count);
  return report;
}

}  // namespace floor_calibration_internal

FloorCalibrationReport CalibrateFloor(std::span<const core::Camera> cameras_in_rig,
                                      const core::CalibrationLFrame& lframe, std::span<const core::CameraFrame> frames,
                                      const FloorCalibrationOptions& options) {
  return floor_calibration_internal::CalibrateFloorImpl(cameras_in_rig, lframe, frames, options);
}

core::Rig RigInWorld(std::span<const core::Camera> cameras_in_rig, const core::Rigid3& lframe_from_rig,
                     double frame_rate_hz) {
  core::Rig rig;
  rig.frame_rate_hz = frame_rate_hz;
  const core::Rigid3 rig_from_world = lframe_from_rig.Inverse();
  for (int i = 0; i < static_cast<int>(cameras_in_rig.size()); ++i) {
    core::Camera camera = cameras_in_rig[i];
    camera.id = core::CameraId(i);
    camera.cam_from_world = cameras_in_rig[i].cam_from_world * rig_from_world;
    rig.cameras.push_back(std::move(camera));
  }
  return rig;
}

}  // namespace opticap::calib
