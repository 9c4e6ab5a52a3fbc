// DetectBlobs against OpenCV's threshold + connectedComponentsWithStats +
// per-component intensity-weighted moments on the default walk's frames:
// with the same threshold, the same dark level, no ring and nothing rejected
// but by size, both give the same blobs (the pipeline that
// bench/blob_detect_bench.cc times against DetectBlobs).

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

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

// Centroids of the Mono8 image's 8-connected components of pixels >= level
// whose area lies in [min_area, max_area], weighted by grey level − dark.
std::vector<Eigen::Vector2d> OpenCvCentroids(const core::Image& image, int level, double dark, double min_area,
                                             double max_area) {
  const cv::Mat mat(image.Height(), image.Width(), CV_8UC1, const_cast<std::uint8_t*>(image.Bytes().data()));
  cv::Mat binary, labels, stats, centroids;
  cv::threshold(mat, binary, level - 1, 255, cv::THRESH_BINARY);
  const int count = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);
  std::vector<Eigen::Vector2d> result;
  cv::Mat weights;
  for (int i = 1; i < count; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < min_area || area > max_area) continue;
    const cv::Rect box(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                       stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
    mat(box).convertTo(weights, CV_64F, 1.0, -dark);
    weights.setTo(0.0, labels(box) != i);
    const cv::Moments m = cv::moments(weights);
    result.emplace_back(box.x + m.m10 / m.m00, box.y + m.m01 / m.m00);
  }
  return result;
}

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
  const int level = static_cast<int>(std::ceil(options.threshold * 255 - 1e-9));
  const double dark = options.background_level * 255;
  const double min_area = std::numbers::pi * 0.25 * options.min_diameter_px * options.min_diameter_px;
  const double max_area = std::numbers::pi * 0.25 * options.max_diameter_px * options.max_diameter_px;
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
        const std::vector<Eigen::Vector2d> theirs = OpenCvCentroids(image, level, dark, min_area, max_area);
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

}  // namespace
}  // namespace opticap::detect
