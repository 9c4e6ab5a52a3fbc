// Blob detection on the default walk's 1280×1024 Mono8 frames (8 cameras,
// 41 markers, noise, ghosts; synthetic/scene.h): DetectBlobs against the
// OpenCV pipeline cv::threshold + cv::connectedComponentsWithStats +
// cv::moments of each component's intensity-weighted ROI
// (OpenCvBlobCentroids, detect/src/opencv_blob_baseline.h), in the same run,
// on the same frames, with the camera threshold (the default scene) and on
// raw frames (camera_threshold = 0, every pixel noisy). Goal: DetectBlobs
// >= 3× faster than the OpenCV pipeline. With ring_px = 0 and the same
// threshold, dark level and size limits, the two give the same centroids
// (detect/src/blob_detector_opencv_test.cc, which checks this routine).
//
// usage: blob_detect_bench [--benchmark_*]

#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "baseline_ratio.h"
#include "opencv_blob_baseline.h"
#include "opticap/core/image.h"
#include "opticap/detect/blob_detector.h"
#include "opticap/synthetic/ghosts.h"
#include "opticap/synthetic/marker_imaging.h"
#include "opticap/synthetic/procedural_motion.h"
#include "opticap/synthetic/scene.h"
#include "opticap/synthetic/seeded_random.h"
#include "opticap/synthetic/subject.h"
#include "opticap/synthetic/subject_pose.h"
#include "opticap/synthetic/visibility.h"

namespace {

namespace synthetic = opticap::synthetic;
namespace detect = opticap::detect;
using opticap::core::Image;

// Frames 0, 30, ..., 210 of the walk in all 8 cameras: 64 images.
constexpr int kFrameStep = 30;

std::vector<Image> RenderWalk(bool camera_threshold) {
  const synthetic::Scene scene = synthetic::BuiltInScene("walk");
  const opticap::core::Rig rig = synthetic::SceneRig(scene);
  const synthetic::Subject subject = synthetic::MakeCmu41Subject(scene.subject);
  const opticap::core::Motion motion = synthetic::MakeProceduralMotion(subject, scene.motion.procedural);
  synthetic::ImagingOptions imaging = scene.imaging;
  if (!camera_threshold) imaging.camera_threshold = 0.0;
  synthetic::SeededRandom random(scene.seed);
  std::vector<Image> images;
  for (std::size_t frame = 0; frame < motion.frames.size(); frame += kFrameStep) {
    const synthetic::PosedSubject posed = synthetic::PoseSubject(subject, motion.frames[frame]);
    for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
      const opticap::core::Camera& camera = rig.cameras[c];
      std::vector<synthetic::MarkerSphere> spheres;
      for (const Eigen::Vector3d& p : posed.markers_in_world) spheres.push_back({p, 0.5 * scene.marker_diameter_m, 1.0});
      const auto visibility = synthetic::ComputeVisibility(camera, spheres, posed.capsules_in_world, scene.visibility);
      std::unique_ptr<bool[]> visible(new bool[spheres.size()]);
      for (std::size_t i = 0; i < spheres.size(); ++i) visible[i] = visibility[i] == synthetic::MarkerVisibility::kVisible;
      Image image;
      synthetic::RenderMarkerImage(camera, spheres, std::span<const bool>(visible.get(), spheres.size()), imaging,
                                   random, image);
      synthetic::DrawSpots(synthetic::GhostSpotsAt(scene.ghosts, static_cast<int>(c), camera.image_size,
                                                   static_cast<std::int64_t>(frame), scene.seed),
                           imaging, image);
      synthetic::ApplyCameraThreshold(imaging, image);
      images.push_back(std::move(image));
    }
  }
  return images;
}

const std::vector<Image>& Frames(bool camera_threshold) {
  static const std::vector<Image> thresholded = RenderWalk(true);
  static const std::vector<Image> raw = RenderWalk(false);
  return camera_threshold ? thresholded : raw;
}

detect::BlobDetectorOptions BenchOptions(int ring_px) {
  detect::BlobDetectorOptions options;
  options.background_level = 0.02;  // the scene's dark level, given to both
  options.ring_px = ring_px;
  return options;
}

// state.range(0): 1 with the camera threshold, 0 raw frames.
void BM_DetectBlobs(benchmark::State& state) {
  const std::vector<Image>& frames = Frames(state.range(0) != 0);
  const detect::BlobDetectorOptions options = BenchOptions(1);
  std::size_t index = 0;
  for (auto _ : state) {
    auto blobs = detect::DetectBlobs(frames[index++ % frames.size()], options);
    benchmark::DoNotOptimize(blobs.data());
  }
  state.SetItemsProcessed(state.iterations());  // camera-frames
}

void BM_DetectBlobsNoRing(benchmark::State& state) {
  const std::vector<Image>& frames = Frames(state.range(0) != 0);
  const detect::BlobDetectorOptions options = BenchOptions(0);
  std::size_t index = 0;
  for (auto _ : state) {
    auto blobs = detect::DetectBlobs(frames[index++ % frames.size()], options);
    benchmark::DoNotOptimize(blobs.data());
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_OpenCvBlobs(benchmark::State& state) {
  const std::vector<Image>& frames = Frames(state.range(0) != 0);
  const detect::BlobDetectorOptions options = BenchOptions(0);
  std::vector<Eigen::Vector2d> centroids_px;
  std::size_t index = 0;
  for (auto _ : state) {
    detect::OpenCvBlobCentroids(frames[index++ % frames.size()], options, centroids_px);
    benchmark::DoNotOptimize(centroids_px.data());
  }
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_DetectBlobs)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DetectBlobsNoRing)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OpenCvBlobs)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core, as DetectBlobs
  Frames(true);          // rendered before timing
  opticap::bench::BaselineRatioReporter reporter;
  reporter.AddRatio("BM_DetectBlobs/1", "BM_OpenCvBlobs/1", ">= 3x faster: ratio <= 0.33");
  reporter.AddRatio("BM_DetectBlobs/0", "BM_OpenCvBlobs/0", ">= 3x faster: ratio <= 0.33");
  reporter.AddRatio("BM_DetectBlobsNoRing/1", "BM_OpenCvBlobs/1");
  reporter.AddRatio("BM_DetectBlobsNoRing/0", "BM_OpenCvBlobs/0");
  return opticap::bench::RunWithRatios(argc, argv, reporter);
}
