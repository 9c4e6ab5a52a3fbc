#pragma once
// Synthetic takes for the reconstruction benches: per frame, one CameraFrame
// per rig camera holding the centroids a detector would report, with the
// true marker positions beside them.
//
// - the walk: the built-in "walk" scene (synthetic/scene.h: 1280×1024
//   cameras, the 41-marker subject walking, body and marker occlusion,
//   ghosts). Centroids are the projections of the visible marker centres
//   plus kCentroidNoisePx of Gaussian noise per axis, and the scene's ghost
//   spots (also with that noise).
// - the rotating cloud: N markers uniform in a 2×2×2 m volume (x, y in
//   [-1, 1], z in [0, 2], at least 3 cm apart) turning together about the
//   vertical axis at 0.6 rad/s (up to 0.85 m/s), seen by a ring of C
//   cameras (synthetic/rig_generator.h), no occlusion and no ghosts: every
//   marker in a camera's image is seen there.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "opticap/core/camera.h"
#include "opticap/core/observation.h"
#include "opticap/core/rig.h"
#include "opticap/synthetic/seeded_random.h"

namespace opticap::bench {

inline constexpr double kCentroidNoisePx = 0.03;

struct SyntheticTake {
  core::Rig rig;
  // [frame][camera]: frames[i] holds frame index first_frame + i.
  std::vector<std::vector<core::CameraFrame>> frames;
  std::int64_t first_frame = 0;
  // [frame][marker]: true marker positions of every frame from 0.
  std::vector<std::vector<Eigen::Vector3d>> markers_in_world;
};

// Appends a centroid at `pixel` moved by kCentroidNoisePx of noise, when
// the moved position lies in the camera's image.
void AddNoisyCentroid(const core::Camera& camera, const Eigen::Vector2d& pixel, synthetic::SeededRandom& random,
                      core::CameraFrame& frame);

// `count` points uniform in x, y in [-1, 1], z in [0, 2] (metres), at least
// 3 cm apart.
std::vector<Eigen::Vector3d> RandomPointsInCube(int count, synthetic::SeededRandom& random);

// One CameraFrame per rig camera holding a noisy centroid of each point the
// camera's image holds (no occlusion).
std::vector<core::CameraFrame> ObserveWithoutOcclusion(const core::Rig& rig, const std::vector<Eigen::Vector3d>& points,
                                                       std::int64_t frame_index, synthetic::SeededRandom& random);

struct WalkTakeOptions {
  int frame_count = 0;   // frames of the motion; 0: the scene's (240)
  int first_frame = 0;   // frames before this one get no CameraFrames
  int camera_count = 0;  // 0: the scene's (8)
};

SyntheticTake MakeWalkTake(const WalkTakeOptions& options = {});

SyntheticTake MakeRotatingCloudTake(int marker_count, int camera_count, int frame_count);

}  // namespace opticap::bench
