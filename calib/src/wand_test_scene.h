#pragma once
// Test scenes for the wand and floor calibration tests: a synthetic rig's
// cameras imaging 3D points (a waved wand, a still L-frame) as centroids with
// Gaussian noise, markers hidden now and then, ghost blobs, and a few
// camera frames with a wrong wand (its middle marker moved along the line,
// as a ghost on the wand's line would be taken for it).

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "opticap/core/calibration_objects.h"
#include "opticap/core/observation.h"
#include "opticap/core/rig.h"
#include "opticap/core/trajectories.h"
#include "opticap/synthetic/seeded_random.h"
#include "opticap/synthetic/wand.h"

namespace opticap::calib::test_scene {

inline core::CalibrationWand ToCalibrationWand(const synthetic::Wand& wand) {
  core::CalibrationWand calibration_wand;
  calibration_wand.marker_names = wand.marker_names;
  calibration_wand.positions_m = wand.positions_m;
  return calibration_wand;
}

struct ImagingOptions {
  double noise_px = 0.1;        // per coordinate
  int max_ghosts = 2;           // 0..max_ghosts ghost blobs per camera frame, anywhere in the image
  double hide_fraction = 0.03;  // camera frames with one marker hidden
  double wrong_fraction = 0.0;  // camera frames (all markers seen) with marker 1 moved along the line
  double wrong_shift = 0.02;    // ... by this fraction of the first-to-last marker image distance
};

struct ImagedFrames {
  std::vector<core::CameraFrame> frames;
  int wrong_camera_frames = 0;
  std::vector<std::pair<core::CameraId, std::int64_t>> wrong;  // (camera, frame) with a wrong wand
};

// Frame f of `points` (markers in world metres) as each camera of `rig`
// sees it: markers in front of the camera and inside its image.
inline ImagedFrames ImagePoints(const core::Rig& rig, const std::vector<std::vector<Eigen::Vector3d>>& points,
                                const ImagingOptions& options, std::uint64_t seed) {
  ImagedFrames imaged;
  synthetic::SeededRandom random(seed);
  for (std::size_t f = 0; f < points.size(); ++f) {
    for (const core::Camera& camera : rig.cameras) {
      core::CameraFrame frame;
      frame.camera = camera.id;
      frame.frame = static_cast<std::int64_t>(f);
      std::vector<Eigen::Vector2d> exact;
      std::vector<bool> visible;
      for (const Eigen::Vector3d& p : points[f]) {
        const auto pixel = camera.ProjectToPixel(p);
        const bool in = pixel.has_value() && camera.InImage(*pixel);
        visible.push_back(in);
        exact.push_back(in ? *pixel : Eigen::Vector2d::Zero());
      }
      bool all_visible = true;
      for (bool v : visible) all_visible = all_visible && v;
      if (random.Uniform() < options.hide_fraction) {
        visible[random.UniformInt(0, static_cast<int>(visible.size()) - 1)] = false;
      } else if (all_visible && exact.size() >= 3 && random.Uniform() < options.wrong_fraction) {
        exact[1] += options.wrong_shift * (exact.back() - exact.front());
        ++imaged.wrong_camera_frames;
        imaged.wrong.push_back({camera.id, frame.frame});
      }
      for (std::size_t m = 0; m < exact.size(); ++m) {
        if (!visible[m]) continue;
        core::Centroid centroid;
        centroid.position_px =
            exact[m] + Eigen::Vector2d(random.Normal(0.0, options.noise_px), random.Normal(0.0, options.noise_px));
        centroid.diameter_px = 4.0;
        frame.centroids.push_back(centroid);
      }
      const int ghosts = options.max_ghosts > 0 ? random.UniformInt(0, options.max_ghosts) : 0;
      for (int g = 0; g < ghosts; ++g) {
        core::Centroid ghost;
        ghost.position_px = {random.Uniform(0.0, camera.image_size.width_px - 1.0),
                             random.Uniform(0.0, camera.image_size.height_px - 1.0)};
        ghost.diameter_px = 3.0;
        frame.centroids.push_back(ghost);
      }
      // Blobs come in no particular order.
      for (int i = static_cast<int>(frame.centroids.size()) - 1; i > 0; --i) {
        std::swap(frame.centroids[i], frame.centroids[random.UniformInt(0, i)]);
      }
      imaged.frames.push_back(std::move(frame));
    }
  }
  return imaged;
}

inline std::vector<std::vector<Eigen::Vector3d>> PointsOf(const core::MarkerTrajectories& trajectories) {
  std::vector<std::vector<Eigen::Vector3d>> points(trajectories.FrameCount());
  for (int f = 0; f < trajectories.FrameCount(); ++f) {
    for (int m = 0; m < trajectories.MarkerCount(); ++m) points[f].push_back(trajectories.At(f, m).p_in_world);
  }
  return points;
}

// The rig's cameras with their poses forgotten (only intrinsics kept).
inline std::vector<core::Camera> WithoutPoses(const core::Rig& rig) {
  std::vector<core::Camera> cameras = rig.cameras;
  for (core::Camera& camera : cameras) camera.cam_from_world = core::Rigid3::Identity();
  return cameras;
}

}  // namespace opticap::calib::test_scene
