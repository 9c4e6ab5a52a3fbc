// DetectBlobs against OpenCV's threshold + connectedComponentsWithStats +
// per-component intensity-weighted moments (OpenCvBlobCentroids,
// opencv_blob_baseline.h) on the default walk's frames: with the same
// threshold, the same dark level, no ring and nothing rejected but by size,
// both give the same blobs. bench/blob_detect_bench.cc times the same
// routine against DetectBlobs.

#include <cstdio>
#include <limits>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "opencv_blob_baseline.h"
#include "opticap/core/error.h"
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

namespace opticap::detect {
namespace {

TEST(BlobDetectorOpenCv, SameBlobsAsOpenCvOnTheWalk) {
  const synthetic::Scene scene = synthetic::BuiltInScene("walk");
  const core::Rig rig = synthetic::SceneRig(scene);
  const synthetic::Subject subject = synthetic::MakeCmu41Subject(scene.subject);
  const core::Motion motion = synthetic::MakeProceduralMotion(subject, scene.motion.procedural);
  BlobDetectorOptions options;
  options.background_level = scene.imaging.background_level;
  options.ring_px = 0;
  options.min_roundness = 0.0;
  options.split_merged = false;
  std::vector<Eigen::Vector2d> theirs;
  int compared = 0;
  for (const double camera_threshold : {scene.imaging.camera_threshold, 0.0}) {
    synthetic::ImagingOptions imaging = scene.imaging;
    imaging.camera_threshold = camera_threshold;
    synthetic::SeededRandom random(scene.seed);
    core::Image image;
    for (std::size_t frame = 0; frame < motion.frames.size(); frame += 40) {
      const synthetic::PosedSubject posed = synthetic::PoseSubject(subject, motion.frames[frame]);
      for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
        const core::Camera& camera = rig.cameras[c];
        std::vector<synthetic::MarkerSphere> spheres;
        for (const Eigen::Vector3d& p : posed.markers_in_world) spheres.push_back({p, 0.5 * scene.marker_diameter_m, 1.0});
        const auto visibility = synthetic::ComputeVisibility(camera, spheres, posed.capsules_in_world, scene.visibility);
        std::unique_ptr<bool[]> visible(new bool[spheres.size()]);
        for (std::size_t i = 0; i < spheres.size(); ++i) visible[i] = visibility[i] == synthetic::MarkerVisibility::kVisible;
        synthetic::RenderMarkerImage(camera, spheres, std::span<const bool>(visible.get(), spheres.size()), imaging,
                                     random, image);
        const auto ghosts = synthetic::GhostSpotsAt(scene.ghosts, static_cast<int>(c), camera.image_size,
                                                    static_cast<std::int64_t>(frame), scene.seed);
        synthetic::DrawSpots(ghosts, imaging, image);
        synthetic::ApplyCameraThreshold(imaging, image);
        const std::vector<core::Centroid> ours = DetectBlobs(image, options);
        OpenCvBlobCentroids(image, options, theirs);
        ASSERT_EQ(ours.size(), theirs.size()) << "camera " << c << " frame " << frame;
        for (const core::Centroid& blob : ours) {
          double best = std::numeric_limits<double>::infinity();
          for (const Eigen::Vector2d& p : theirs) best = std::min(best, (p - blob.position_px).norm());
          EXPECT_LT(best, 1e-6);
          ++compared;
        }
      }
    }
  }
  std::printf("compared %d blobs with OpenCV\n", compared);
  EXPECT_GT(compared, 500);
}

TEST(BlobDetectorOpenCv, BaselineNeedsAFixedThresholdAndAGivenDarkLevel) {
  const core::Image image(core::ImageSize{8, 8}, core::PixelFormat::kMono8);
  std::vector<Eigen::Vector2d> centroids_px;
  BlobDetectorOptions options;
  options.background_level = 0.0;
  EXPECT_NO_THROW(OpenCvBlobCentroids(image, options, centroids_px));
  EXPECT_TRUE(centroids_px.empty());
  options.background_level = -1.0;  // estimated by DetectBlobs, not by the baseline
  EXPECT_THROW(OpenCvBlobCentroids(image, options, centroids_px), core::Error);
  options.background_level = 0.0;
  options.threshold_mode = ThresholdMode::kLocalBackground;
  EXPECT_THROW(OpenCvBlobCentroids(image, options, centroids_px), core::Error);
  options.threshold_mode = ThresholdMode::kFixed;
  EXPECT_THROW(OpenCvBlobCentroids(core::Image(core::ImageSize{8, 8}, core::PixelFormat::kMono16), options,
                                   centroids_px),
               core::Error);
}

}  // namespace
}  // namespace opticap::detect
