// Rendering one 1280×1024 Mono8 camera image of 41 markers with noise on
// (RenderMarkerImage), beside memset of the same image in the same run.
// Goal: >= 200 camera-frames/s on one core. Also: the background and noise
// alone, and the visibility of 41 markers against 20 capsules from 8
// cameras (one frame of a scene).
//
// The markers are a fixed seeded set of points 3–5 m in front of a camera
// with fx = 1000 px and a realistic lens, sized to be 4–10 px across, as a
// subject is seen by the cameras of a room-sized rig.
//
// BM_RenderWalkCameraFrame renders the default walk scene itself (8
// cameras, 1280×1024 Mono8, 41 markers, noise, body and marker occlusion,
// ghosts, the camera threshold; synthetic/scene.h): each iteration the next
// (frame, camera) of the take, its markers' visibility, the image, its ghosts
// and the threshold, as `opticap synth` does before writing a frame.
//
// usage: marker_render_bench [--benchmark_*]

#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "baseline_ratio.h"
#include "opticap/core/camera.h"
#include "opticap/core/image.h"
#include "opticap/synthetic/ghosts.h"
#include "opticap/synthetic/marker_imaging.h"
#include "opticap/synthetic/procedural_motion.h"
#include "opticap/synthetic/scene.h"
#include "opticap/synthetic/seeded_random.h"
#include "opticap/synthetic/subject_pose.h"
#include "opticap/synthetic/visibility.h"

namespace {

namespace synthetic = opticap::synthetic;
using opticap::synthetic::MarkerSphere;

constexpr int kMarkers = 41;

opticap::core::Camera BenchCamera() {
  opticap::core::Camera camera;
  camera.name = "bench";
  camera.image_size = {1280, 1024};
  camera.intrinsics = {1000.0, 1000.0, 645.2, 508.9, 0.0};
  camera.distortion.k1 = -0.08;
  camera.distortion.k2 = 0.01;
  camera.distortion.p1 = 5e-4;
  camera.distortion.p2 = -3e-4;
  return camera;
}

std::vector<MarkerSphere> BenchMarkers(const opticap::core::Camera& camera) {
  opticap::synthetic::SeededRandom random(2024);
  std::vector<MarkerSphere> markers;
  for (int i = 0; i < kMarkers; ++i) {
    const Eigen::Vector2d pixel(random.Uniform(20.0, 1260.0), random.Uniform(20.0, 1004.0));
    const double distance_m = random.Uniform(3.0, 5.0);
    const double diameter_px = random.Uniform(4.0, 10.0);
    MarkerSphere marker;
    marker.p_in_world = distance_m * camera.RayInCamera(pixel).normalized();  // cam_from_world is the identity
    marker.radius_m = 0.5 * diameter_px * distance_m / camera.intrinsics.fx_px;
    markers.push_back(marker);
  }
  return markers;
}

// The walk posed at every frame, and its rig.
struct WalkTake {
  synthetic::Scene scene = synthetic::BuiltInScene("walk");
  opticap::core::Rig rig = synthetic::SceneRig(scene);
  std::vector<synthetic::PosedSubject> frames;

  WalkTake() {
    const synthetic::Subject subject = synthetic::MakeCmu41Subject(scene.subject);
    const opticap::core::Motion motion = synthetic::MakeProceduralMotion(subject, scene.motion.procedural);
    for (const opticap::core::Pose& pose : motion.frames) frames.push_back(synthetic::PoseSubject(subject, pose));
  }
};

const WalkTake& Take() {
  static const WalkTake take;
  return take;
}

// Baseline: every byte of the image written once.
void BM_Memset(benchmark::State& state) {
  opticap::core::Image image({1280, 1024}, opticap::core::PixelFormat::kMono8);
  int value = 0;
  for (auto _ : state) {
    std::memset(image.Bytes().data(), ++value & 0xFF, image.Bytes().size());
    benchmark::DoNotOptimize(image.Bytes().data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_RenderMarkerImage(benchmark::State& state) {
  const opticap::core::Camera camera = BenchCamera();
  const std::vector<MarkerSphere> markers = BenchMarkers(camera);
  const opticap::synthetic::ImagingOptions options;  // Mono8, noise on
  opticap::synthetic::SeededRandom random(7);
  opticap::core::Image image;
  for (auto _ : state) {
    opticap::synthetic::RenderMarkerImage(camera, markers, {}, options, random, image);
    benchmark::DoNotOptimize(image.Bytes().data());
  }
  state.SetItemsProcessed(state.iterations());  // camera-frames
}

void BM_RenderBackgroundOnly(benchmark::State& state) {
  const opticap::core::Camera camera = BenchCamera();
  const opticap::synthetic::ImagingOptions options;
  opticap::synthetic::SeededRandom random(7);
  opticap::core::Image image;
  for (auto _ : state) {
    opticap::synthetic::RenderMarkerImage(camera, {}, {}, options, random, image);
    benchmark::DoNotOptimize(image.Bytes().data());
  }
  state.SetItemsProcessed(state.iterations());
}

// One frame of a scene: 41 markers, 20 capsules, 8 cameras around them.
void BM_ComputeVisibility8Cameras(benchmark::State& state) {
  opticap::synthetic::SeededRandom random(11);
  std::vector<MarkerSphere> markers(kMarkers);
  for (MarkerSphere& marker : markers) {
    marker.p_in_world = {random.Uniform(-0.3, 0.3), random.Uniform(-0.2, 0.2), random.Uniform(0.1, 1.8)};
    marker.radius_m = 0.007;
  }
  std::vector<opticap::synthetic::Capsule> capsules(20);
  for (opticap::synthetic::Capsule& capsule : capsules) {
    capsule.a_in_world = {random.Uniform(-0.25, 0.25), random.Uniform(-0.15, 0.15), random.Uniform(0.1, 1.7)};
    capsule.b_in_world = capsule.a_in_world + Eigen::Vector3d(random.Uniform(-0.1, 0.1), random.Uniform(-0.1, 0.1),
                                                              random.Uniform(0.2, 0.4));
    capsule.radius_m = random.Uniform(0.04, 0.08);
  }
  std::vector<opticap::core::Camera> cameras;
  for (int c = 0; c < 8; ++c) {
    opticap::core::Camera camera = BenchCamera();
    const double angle = 2.0 * 3.14159265358979323846 * c / 8;
    const Eigen::Vector3d centre(4.0 * std::cos(angle), 4.0 * std::sin(angle), 2.2);
    // Looking at (0, 0, 1): z forward, x right, y down.
    const Eigen::Vector3d z = (Eigen::Vector3d(0, 0, 1) - centre).normalized();
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Vector3d y = z.cross(x);
    Eigen::Matrix3d cam_from_world_rotation;
    cam_from_world_rotation << x.transpose(), y.transpose(), z.transpose();
    camera.cam_from_world.rotation = Eigen::Quaterniond(cam_from_world_rotation);
    camera.cam_from_world.translation = -(cam_from_world_rotation * centre);
    cameras.push_back(camera);
  }
  const opticap::synthetic::VisibilityOptions options;
  for (auto _ : state) {
    for (const opticap::core::Camera& camera : cameras) {
      auto visibility = opticap::synthetic::ComputeVisibility(camera, markers, capsules, options);
      benchmark::DoNotOptimize(visibility.data());
    }
  }
  state.SetItemsProcessed(state.iterations());  // frames of 8 cameras
}

void BM_RenderWalkCameraFrame(benchmark::State& state) {
  const WalkTake& take = Take();
  const synthetic::Scene& scene = take.scene;
  const int cameras = static_cast<int>(take.rig.cameras.size());
  const int frames = static_cast<int>(take.frames.size());
  synthetic::SeededRandom random(scene.seed);
  opticap::core::Image image;
  std::vector<synthetic::MarkerSphere> spheres;
  std::int64_t index = 0;
  for (auto _ : state) {
    const int camera_index = static_cast<int>(index % cameras);
    const int frame = static_cast<int>((index / cameras) % frames);
    ++index;
    const opticap::core::Camera& camera = take.rig.cameras[static_cast<std::size_t>(camera_index)];
    const synthetic::PosedSubject& posed = take.frames[static_cast<std::size_t>(frame)];
    spheres.clear();
    for (const Eigen::Vector3d& p_in_world : posed.markers_in_world) {
      spheres.push_back({p_in_world, 0.5 * scene.marker_diameter_m, 1.0});
    }
    const std::vector<synthetic::MarkerVisibility> visibility =
        synthetic::ComputeVisibility(camera, spheres, posed.capsules_in_world, scene.visibility);
    std::unique_ptr<bool[]> visible(new bool[spheres.size()]);
    for (std::size_t i = 0; i < spheres.size(); ++i) visible[i] = visibility[i] == synthetic::MarkerVisibility::kVisible;
    synthetic::RenderMarkerImage(camera, spheres, std::span<const bool>(visible.get(), spheres.size()), scene.imaging,
                                 random, image);
    const auto ghosts = synthetic::GhostSpotsAt(scene.ghosts, camera_index, camera.image_size, frame, scene.seed);
    synthetic::DrawSpots(ghosts, scene.imaging, image);
    synthetic::ApplyCameraThreshold(scene.imaging, image);
    benchmark::DoNotOptimize(image.Bytes().data());
  }
  state.SetItemsProcessed(state.iterations());  // camera-frames
}

BENCHMARK(BM_Memset)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RenderMarkerImage)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RenderWalkCameraFrame)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RenderBackgroundOnly)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ComputeVisibility8Cameras)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  Take();  // the walk posed before timing
  opticap::bench::BaselineRatioReporter reporter;
  // The goal is absolute (items_per_second = camera-frames/s >= 200); the
  // ratio says what the machine was doing meanwhile.
  reporter.AddRatio("BM_RenderMarkerImage", "BM_Memset");
  reporter.AddRatio("BM_RenderWalkCameraFrame", "BM_Memset");
  reporter.AddRatio("BM_RenderBackgroundOnly", "BM_Memset");
  return opticap::bench::RunWithRatios(argc, argv, reporter);
}
