#include "opticap/calib/wand_detection.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "opticap/core/error.h"

namespace opticap::calib {
namespace wand_detection_internal {

// Ratios of consecutive gaps, g[i] / g[i + 1].
std::vector<double> GapRatios(const std::vector<double>& gaps) {
  std::vector<double> ratios;
  for (std::size_t i = 0; i + 1 < gaps.size(); ++i) ratios.push_back(gaps[i] / gaps[i + 1]);
  return ratios;
}

// Cross-ratio of four points on a line at positions a < b < c < d:
// (ac · bd) / (bc · ad), the same for any perspective image of them.
double CrossRatio(double a, double b, double c, double d) { return ((c - a) * (d - b)) / ((c - b) * (d - a)); }

std::vector<double> CrossRatios(const std::vector<double>& positions) {
  std::vector<double> ratios;
  for (std::size_t i = 0; i + 3 < positions.size(); ++i) {
    ratios.push_back(CrossRatio(positions[i], positions[i + 1], positions[i + 2], positions[i + 3]));
  }
  return ratios;
}

double RelativeMismatch(const std::vector<double>& measured, const std::vector<double>& expected) {
  double worst = 0.0;
  for (std::size_t i = 0; i < measured.size(); ++i) {
    worst = std::max(worst, std::abs(measured[i] / expected[i] - 1.0));
  }
  return worst;
}

struct WandShape {
  std::vector<double> forward_ratios;
  std::vector<double> backward_ratios;
  std::vector<double> cross_ratios;  // the same read backwards
};

WandShape ShapeOf(const core::CalibrationWand& wand) {
  std::vector<double> gaps;
  for (int i = 0; i + 1 < wand.MarkerCount(); ++i) gaps.push_back(wand.positions_m[i + 1] - wand.positions_m[i]);
  WandShape shape;
  shape.forward_ratios = GapRatios(gaps);
  std::reverse(gaps.begin(), gaps.end());
  shape.backward_ratios = GapRatios(gaps);
  shape.cross_ratios = CrossRatios(wand.positions_m);
  return shape;
}

// Chooses `count` of `pool` (ascending index sets) and calls visit on each.
template <typename Visit>
void ForEachSubset(const std::vector<int>& pool, int count, std::vector<int>& chosen, std::size_t start, Visit& visit) {
  if (static_cast<int>(chosen.size()) == count) {
    visit(chosen);
    return;
  }
  for (std::size_t i = start; i < pool.size(); ++i) {
    chosen.push_back(pool[i]);
    ForEachSubset(pool, count, chosen, i + 1, visit);
    chosen.pop_back();
  }
}

}  // namespace wand_detection_internal

void WandDetectionOptions::Check() const {
  if (max_blobs < 3)
    throw core::Error("wand detection: max_blobs must be at least 3, got " + std::to_string(max_blobs));
}

namespace wand_detection_internal {

WandFrameDetection FindWand(const core::Camera& camera, const core::CalibrationWand& wand,
                            std::span<const core::Centroid> centroids, const WandDetectionOptions& options) {
  WandFrameDetection result;
  const int marker_count = wand.MarkerCount();
  std::vector<int> usable;
  for (int i = 0; i < static_cast<int>(centroids.size()); ++i) {
    if (options.skip_merged && centroids[i].merged) continue;
    if (!centroids[i].position_px.allFinite()) continue;
    usable.push_back(i);
  }
  if (static_cast<int>(usable.size()) > options.max_blobs) {
    result.status = WandFrameStatus::kTooManyBlobs;
    return result;
  }
  if (static_cast<int>(usable.size()) < marker_count) return result;

  // Ideal (undistorted pinhole) pixels with the camera's focal lengths.
  const core::Intrinsics& k = camera.intrinsics;
  std::vector<Eigen::Vector2d> ideal(centroids.size(), Eigen::Vector2d::Zero());
  for (int i : usable) {
    const Eigen::Vector3d ray = camera.RayInCamera(centroids[i].position_px);
    ideal[i] = {k.fx_px * ray.x() + k.cx_px, k.fy_px * ray.y() + k.cy_px};
  }
  const WandShape shape = ShapeOf(wand);
  const double tolerance_px = wand.collinearity_tolerance_px;

  struct Candidate {
    std::vector<int> blob_of_marker;
  };
  std::vector<Candidate> candidates;
  bool ambiguous = false;
  std::vector<int> chosen;
  for (std::size_t ia = 0; ia < usable.size(); ++ia) {
    for (std::size_t ib = ia + 1; ib < usable.size(); ++ib) {
      const int a = usable[ia];
      const int b = usable[ib];
      const Eigen::Vector2d axis = ideal[b] - ideal[a];
      const double length = axis.norm();
      if (length < 4.0 * tolerance_px) continue;
      const Eigen::Vector2d direction = axis / length;
      // Blobs strictly between the two ends and near their line.
      std::vector<std::pair<double, int>> inner;
      for (int c : usable) {
        if (c == a || c == b) continue;
        const Eigen::Vector2d offset = ideal[c] - ideal[a];
        const double along = offset.dot(direction);
        const double across = std::abs(offset.x() * direction.y() - offset.y() * direction.x());
        if (along > tolerance_px && along < length - tolerance_px && across <= tolerance_px)
          inner.push_back({along, c});
      }
      if (static_cast<int>(inner.size()) < marker_count - 2) continue;
      std::sort(inner.begin(), inner.end());
      std::vector<int> pool;
      for (const auto& [along, c] : inner) pool.push_back(c);
      auto visit = [&](const std::vector<int>& subset) {
        std::vector<int> ordered{a};
        ordered.insert(ordered.end(), subset.begin(), subset.end());
        ordered.push_back(b);
        std::vector<double> along_line;
        for (int c : ordered) along_line.push_back((ideal[c] - ideal[a]).dot(direction));
        std::vector<double> gaps;
        for (std::size_t i = 0; i + 1 < along_line.size(); ++i) gaps.push_back(along_line[i + 1] - along_line[i]);
        if (*std::min_element(gaps.begin(), gaps.end()) <= 0.0) return;
        const std::vector<double> ratios = GapRatios(gaps);
        if (marker_count >= 4 && RelativeMismatch(CrossRatios(along_line), shape.cross_ratios) > wand.ratio_tolerance) {
          return;
        }
        const bool forward = RelativeMismatch(ratios, shape.forward_ratios) <= wand.ratio_tolerance;
        const bool backward = RelativeMismatch(ratios, shape.backward_ratios) <= wand.ratio_tolerance;
        if (forward && backward) {
          ambiguous = true;
          return;
        }
        if (!forward && !backward) return;
        if (backward) std::reverse(ordered.begin(), ordered.end());
        candidates.push_back({ordered});
      };
      ForEachSubset(pool, marker_count - 2, chosen, 0, visit);
    }
  }
  if (ambiguous || candidates.size() > 1) {
    result.status = WandFrameStatus::kAmbiguous;
    return result;
  }
  if (candidates.empty()) return result;
  result.status = WandFrameStatus::kFound;
  result.blob_of_marker = candidates.front().blob_of_marker;
  for (int blob : result.blob_of_marker) result.marker_px.push_back(centroids[blob].position_px);
  return result;
}

}  // namespace wand_detection_internal

WandFrameDetection FindWandInFrame(const core::Camera& camera, const core::CalibrationWand& wand,
                                   std::span<const core::Centroid> centroids, const WandDetectionOptions& options) {
  return wand_detection_internal::FindWand(camera, wand, centroids, options);
}

WandDetectionReport DetectWand(std::span<const core::Camera> cameras, const core::CalibrationWand& wand,
                               std::span<const core::CameraFrame> frames, const WandDetectionOptions& options) {
  wand.Check();
  options.Check();
  WandDetectionReport report;
  std::map<core::CameraId, int> index_of_camera;
  for (int i = 0; i < static_cast<int>(cameras.size()); ++i) {
    if (!index_of_camera.emplace(cameras[i].id, i).second) {
      throw core::Error("wand detection: camera id " + std::to_string(cameras[i].id.value()) + " given twice");
    }
    report.per_camera.push_back({cameras[i].name, cameras[i].id});
  }
  std::set<std::pair<core::CameraId, std::int64_t>> seen;
  for (const core::CameraFrame& frame : frames) {
    const auto found = index_of_camera.find(frame.camera);
    if (found == index_of_camera.end()) {
      throw core::Error("wand detection: frame " + std::to_string(frame.frame) + " is of camera id " +
                        std::to_string(frame.camera.value()) + ", which is not among the cameras given");
    }
    const core::Camera& camera = cameras[found->second];
    if (!seen.insert({frame.camera, frame.frame}).second) {
      throw core::Error("wand detection: " + camera.name + ": frame " + std::to_string(frame.frame) + " given twice");
    }
    if (frame.dropped) continue;
    WandDetectionCameraCount& count = report.per_camera[found->second];
    ++count.frames;
    WandFrameDetection detection = FindWandInFrame(camera, wand, frame.centroids, options);
    switch (detection.status) {
      case WandFrameStatus::kFound:
        ++count.wand_found;
        report.observations.push_back({frame.camera, frame.frame, std::move(detection.marker_px)});
        break;
      case WandFrameStatus::kAmbiguous:
        ++count.ambiguous;
        break;
      case WandFrameStatus::kTooManyBlobs:
        ++count.too_many_blobs;
        break;
      case WandFrameStatus::kNotFound:
        break;
    }
  }
  std::sort(report.observations.begin(), report.observations.end(),
            [](const WandObservation& x, const WandObservation& y) {
              return std::pair(x.frame, x.camera) < std::pair(y.frame, y.camera);
            });
  return report;
}

}  // namespace opticap::calib
