#pragma once
// Hand-built scenes for the triangulate/ tests: a ring of cameras around and
// above the capture volume, looking at its centre, and the exact (or noisy)
// projections of chosen points into them. Core types only.

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "opticap/core/observation.h"
#include "opticap/core/rig.h"

namespace opticap::triangulate::testing {

struct RingRigOptions {
  int camera_count = 8;
  double mount_distance_m = 4.5;  // horizontal distance from the target
  double mount_height_m = 3.0;
  Eigen::Vector3d target_in_world{0.0, 0.0, 1.25};
  double fx_px = 1200.0;
  core::ImageSize image_size{1280, 1024};
  core::Distortion distortion{-0.1, 0.02, 2e-4, -1e-4, 0.0};
};

// Camera i at azimuth 2π i / n, named "camNN", id i, image x axis horizontal.
core::Rig MakeRingRig(const RingRigOptions& options = {});

struct ProjectedFrame {
  std::vector<core::CameraFrame> frames;         // one per camera
  std::vector<std::vector<int>> point_of_centroid;  // [camera][centroid]: index into the points, -1 for extras
};

// The projections of `points` into every camera where they are in front
// and at least 1 px inside the image, in point order, each moved by
// Gaussian noise of noise_px per axis (drawn from `seed`).
ProjectedFrame ProjectPoints(const core::Rig& rig, std::span<const Eigen::Vector3d> points, double noise_px = 0.0,
                             std::uint32_t seed = 1, std::int64_t frame = 0);

// Points uniform in the box centre ± half_extent, at least min_separation_m
// from each other.
std::vector<Eigen::Vector3d> RandomPoints(int count, const Eigen::Vector3d& centre, const Eigen::Vector3d& half_extent,
                                          double min_separation_m, std::uint32_t seed);

// How many cameras see `p_in_world` (in front, ≥ 1 px inside the image).
int ViewCount(const core::Rig& rig, const Eigen::Vector3d& p_in_world);

}  // namespace opticap::triangulate::testing
