#include "synthetic_takes.h"

#include <utility>

#include <Eigen/Geometry>

#include "opticap/core/motion.h"
#include "opticap/synthetic/ghosts.h"
#include "opticap/synthetic/procedural_motion.h"
#include "opticap/synthetic/rig_generator.h"
#include "opticap/synthetic/scene.h"
#include "opticap/synthetic/subject.h"
#include "opticap/synthetic/subject_pose.h"
#include "opticap/synthetic/visibility.h"

namespace opticap::bench {

void AddNoisyCentroid(const core::Camera& camera, const Eigen::Vector2d& pixel, synthetic::SeededRandom& random,
                      core::CameraFrame& frame) {
  core::Centroid centroid;
  centroid.position_px = pixel + kCentroidNoisePx * Eigen::Vector2d(random.Normal(), random.Normal());
  centroid.diameter_px = 5.0;
  centroid.intensity = 1000.0;
  if (camera.InImage(centroid.position_px)) frame.centroids.push_back(centroid);
}

std::vector<Eigen::Vector3d> RandomPointsInCube(int count, synthetic::SeededRandom& random) {
  std::vector<Eigen::Vector3d> points;
  while (static_cast<int>(points.size()) < count) {
    const Eigen::Vector3d p(random.Uniform(-1.0, 1.0), random.Uniform(-1.0, 1.0), random.Uniform(0.0, 2.0));
    bool far = true;
    for (const Eigen::Vector3d& q : points) far = far && (p - q).norm() >= 0.03;
    if (far) points.push_back(p);
  }
  return points;
}

std::vector<core::CameraFrame> ObserveWithoutOcclusion(const core::Rig& rig, const std::vector<Eigen::Vector3d>& points,
                                                       std::int64_t frame_index, synthetic::SeededRandom& random) {
  std::vector<core::CameraFrame> frames;
  for (const core::Camera& camera : rig.cameras) {
    core::CameraFrame frame;
    frame.camera = camera.id;
    frame.frame = frame_index;
    for (const Eigen::Vector3d& p : points) {
      const auto pixel = camera.ProjectToPixel(p);
      if (pixel && camera.InImage(*pixel)) AddNoisyCentroid(camera, *pixel, random, frame);
    }
    frames.push_back(std::move(frame));
  }
  return frames;
}

SyntheticTake MakeWalkTake(const WalkTakeOptions& options) {
  synthetic::Scene scene = synthetic::BuiltInScene("walk");
  if (options.camera_count > 0) scene.rig.camera_count = options.camera_count;
  SyntheticTake out;
  out.rig = synthetic::SceneRig(scene);
  out.first_frame = options.first_frame;
  const synthetic::Subject subject = synthetic::MakeCmu41Subject(scene.subject);
  synthetic::ProceduralMotionOptions motion_options = scene.motion.procedural;
  if (options.frame_count > 0) motion_options.frame_count = options.frame_count;
  const core::Motion motion = synthetic::MakeProceduralMotion(subject, motion_options);
  synthetic::SeededRandom random(scene.seed);
  for (std::size_t f = 0; f < motion.frames.size(); ++f) {
    const synthetic::PosedSubject posed = synthetic::PoseSubject(subject, motion.frames[f]);
    out.markers_in_world.push_back(posed.markers_in_world);
    if (static_cast<int>(f) < options.first_frame) continue;
    std::vector<synthetic::MarkerSphere> spheres;
    for (const Eigen::Vector3d& p : posed.markers_in_world) spheres.push_back({p, 0.5 * scene.marker_diameter_m, 1.0});
    std::vector<core::CameraFrame> frames;
    for (std::size_t c = 0; c < out.rig.cameras.size(); ++c) {
      const core::Camera& camera = out.rig.cameras[c];
      core::CameraFrame frame;
      frame.camera = camera.id;
      frame.frame = static_cast<std::int64_t>(f);
      const auto visibility = synthetic::ComputeVisibility(camera, spheres, posed.capsules_in_world, scene.visibility);
      for (std::size_t m = 0; m < spheres.size(); ++m) {
        if (visibility[m] == synthetic::MarkerVisibility::kVisible) {
          AddNoisyCentroid(camera, *camera.ProjectToPixel(spheres[m].p_in_world), random, frame);
        }
      }
      for (const synthetic::GhostSpot& ghost : synthetic::GhostSpotsAt(scene.ghosts, static_cast<int>(c),
                                                                       camera.image_size,
                                                                       static_cast<std::int64_t>(f), scene.seed)) {
        AddNoisyCentroid(camera, ghost.centre_px, random, frame);
      }
      frames.push_back(std::move(frame));
    }
    out.frames.push_back(std::move(frames));
  }
  return out;
}

SyntheticTake MakeRotatingCloudTake(int marker_count, int camera_count, int frame_count) {
  synthetic::RigOptions rig_options;
  rig_options.camera_count = camera_count;
  SyntheticTake out;
  out.rig = synthetic::GenerateRig(rig_options, 7);
  synthetic::SeededRandom random(static_cast<std::uint64_t>(marker_count * 1000 + camera_count));
  const std::vector<Eigen::Vector3d> start_in_world = RandomPointsInCube(marker_count, random);
  constexpr double kTurnRateRadPerS = 0.6;
  for (int f = 0; f < frame_count; ++f) {
    const double angle_rad = kTurnRateRadPerS * f / rig_options.frame_rate_hz;
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    std::vector<Eigen::Vector3d> points;
    for (const Eigen::Vector3d& p : start_in_world) points.push_back(turn * p);
    out.frames.push_back(ObserveWithoutOcclusion(out.rig, points, f, random));
    out.markers_in_world.push_back(std::move(points));
  }
  return out;
}

}  // namespace opticap::bench
