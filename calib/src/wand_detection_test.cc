#include "opticap/calib/wand_detection.h"

#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "opticap/core/error.h"
#include "opticap/synthetic/rig_generator.h"
#include "opticap/synthetic/seeded_random.h"
#include "opticap/synthetic/wand.h"
#include "wand_test_scene.h"

namespace opticap::calib {
namespace {

core::Centroid Blob(const Eigen::Vector2d& pixel) {
  core::Centroid centroid;
  centroid.position_px = pixel;
  centroid.diameter_px = 4.0;
  return centroid;
}

// A camera looking along +z from the origin (no distortion), and the wand
// held across its view at depth 3 m.
struct View {
  core::Camera camera;
  core::CalibrationWand wand;
  std::vector<Eigen::Vector2d> markers_px;

  View(const synthetic::Wand& synthetic_wand, const Eigen::Vector3d& direction = Eigen::Vector3d(1.0, 0.3, 0.4)) {
    camera.id = core::CameraId(0);
    camera.name = "cam00";
    camera.image_size = {1280, 1024};
    camera.intrinsics = {1200.0, 1200.0, 640.0, 512.0};
    wand = test_scene::ToCalibrationWand(synthetic_wand);
    const Eigen::Vector3d start(-0.2, 0.05, 3.0);
    for (double s : wand.positions_m) markers_px.push_back(*camera.ProjectToPixel(start + s * direction.normalized()));
  }
};

TEST(FindWandInFrame, FindsAThreeMarkerWandAmongGhostsAndNamesItsEnds) {
  const View view(synthetic::MakeWand3());
  // Blobs in a scrambled order, with ghosts around.
  std::vector<core::Centroid> blobs = {Blob({100, 900}),         Blob(view.markers_px[2]), Blob({1000, 80}),
                                       Blob(view.markers_px[0]), Blob({640, 700}),         Blob(view.markers_px[1])};
  const WandFrameDetection detection = FindWandInFrame(view.camera, view.wand, blobs);
  ASSERT_EQ(detection.status, WandFrameStatus::kFound);
  EXPECT_THAT(detection.blob_of_marker, testing::ElementsAre(3, 5, 1));
  for (int m = 0; m < 3; ++m) EXPECT_EQ(detection.marker_px[m], view.markers_px[m]);
}

TEST(FindWandInFrame, FindsAFiveMarkerWandWhicheverWayItPoints) {
  for (const Eigen::Vector3d& direction : {Eigen::Vector3d(1.0, 0.3, 0.4), Eigen::Vector3d(-1.0, -0.2, 0.6)}) {
    const View view(synthetic::MakeWand5(), direction);
    std::vector<core::Centroid> blobs;
    for (int m = 4; m >= 0; --m) blobs.push_back(Blob(view.markers_px[m]));
    blobs.push_back(Blob({50, 50}));
    const WandFrameDetection detection = FindWandInFrame(view.camera, view.wand, blobs);
    ASSERT_EQ(detection.status, WandFrameStatus::kFound);
    EXPECT_THAT(detection.blob_of_marker, testing::ElementsAre(4, 3, 2, 1, 0));
  }
}

TEST(FindWandInFrame, SkipsAFrameWithAMarkerHidden) {
  const View view(synthetic::MakeWand3());
  const std::vector<core::Centroid> blobs = {Blob(view.markers_px[0]), Blob(view.markers_px[2]), Blob({900, 100})};
  EXPECT_EQ(FindWandInFrame(view.camera, view.wand, blobs).status, WandFrameStatus::kNotFound);
}

TEST(FindWandInFrame, RejectsBlobsOffTheLineOrAtTheWrongRatio) {
  const View view(synthetic::MakeWand3());
  const Eigen::Vector2d along = (view.markers_px[2] - view.markers_px[0]).normalized();
  const Eigen::Vector2d across(-along.y(), along.x());
  // The middle marker 5 px off the line.
  std::vector<core::Centroid> blobs = {Blob(view.markers_px[0]), Blob(view.markers_px[1] + 5.0 * across),
                                       Blob(view.markers_px[2])};
  EXPECT_EQ(FindWandInFrame(view.camera, view.wand, blobs).status, WandFrameStatus::kNotFound);
  // On the line, at the middle of the wand (ratio 1 instead of 0.32).
  blobs[1] = Blob(0.5 * (view.markers_px[0] + view.markers_px[2]));
  EXPECT_EQ(FindWandInFrame(view.camera, view.wand, blobs).status, WandFrameStatus::kNotFound);
}

TEST(FindWandInFrame, DropsAFrameWithTwoCandidateWands) {
  const View view(synthetic::MakeWand3());
  std::vector<core::Centroid> blobs;
  for (const Eigen::Vector2d& p : view.markers_px) blobs.push_back(Blob(p));
  for (const Eigen::Vector2d& p : view.markers_px) blobs.push_back(Blob(p + Eigen::Vector2d(0.0, 300.0)));
  EXPECT_EQ(FindWandInFrame(view.camera, view.wand, blobs).status, WandFrameStatus::kAmbiguous);
  // A ghost on the line near the middle marker makes two candidate sets.
  blobs.resize(3);
  blobs.push_back(Blob(view.markers_px[1] + 0.01 * (view.markers_px[2] - view.markers_px[0])));
  EXPECT_EQ(FindWandInFrame(view.camera, view.wand, blobs).status, WandFrameStatus::kAmbiguous);
}

TEST(FindWandInFrame, UndistortsBeforeTestingTheLine) {
  View view(synthetic::MakeWand3(), Eigen::Vector3d(1.0, 0.0, 0.0));
  // Strong barrel distortion bends the wand's image: the middle marker lies
  // more than a pixel off the chord between the distorted end markers,
  // twice the collinearity tolerance.
  view.camera.distortion.k1 = -0.3;
  view.wand.collinearity_tolerance_px = 0.5;
  std::vector<core::Centroid> blobs;
  const Eigen::Vector3d start(-0.2, 0.6, 2.0);
  std::vector<Eigen::Vector2d> pixels;
  for (double s : view.wand.positions_m)
    pixels.push_back(*view.camera.ProjectToPixel(start + s * Eigen::Vector3d::UnitX()));
  const Eigen::Vector2d chord = (pixels[2] - pixels[0]).normalized();
  const Eigen::Vector2d offset = pixels[1] - pixels[0];
  ASSERT_GT(std::abs(offset.x() * chord.y() - offset.y() * chord.x()), 1.0);
  for (const Eigen::Vector2d& p : pixels) blobs.push_back(Blob(p));
  const WandFrameDetection detection = FindWandInFrame(view.camera, view.wand, blobs);
  ASSERT_EQ(detection.status, WandFrameStatus::kFound);
  EXPECT_THAT(detection.blob_of_marker, testing::ElementsAre(0, 1, 2));
}

TEST(DetectWand, FindsTheWandInMostFramesOfAWaveAndCountsPerCamera) {
  const core::Rig rig = synthetic::GenerateRig({}, 2);
  synthetic::WandWaveOptions wave;
  wave.frame_count = 200;
  synthetic::SeededRandom random(2);
  const core::MarkerTrajectories trajectories = synthetic::WaveWand(synthetic::MakeWand3(), wave, random);
  test_scene::ImagingOptions imaging;
  imaging.hide_fraction = 0.0;
  const test_scene::ImagedFrames imaged = test_scene::ImagePoints(rig, test_scene::PointsOf(trajectories), imaging, 9);
  const core::CalibrationWand wand = test_scene::ToCalibrationWand(synthetic::MakeWand3());
  const WandDetectionReport report = DetectWand(rig.cameras, wand, imaged.frames);
  ASSERT_EQ(report.per_camera.size(), rig.cameras.size());
  int found = 0;
  for (const WandDetectionCameraCount& count : report.per_camera) {
    EXPECT_EQ(count.frames, 200);
    found += count.wand_found;
  }
  EXPECT_EQ(found, static_cast<int>(report.observations.size()));
  // Every observation is the wand's true image, each marker named right.
  int fully_visible = 0;
  for (const core::Camera& camera : rig.cameras) {
    for (int f = 0; f < trajectories.FrameCount(); ++f) {
      bool all = true;
      for (int m = 0; m < 3; ++m) {
        const auto pixel = camera.ProjectToPixel(trajectories.At(f, m).p_in_world);
        all = all && pixel && camera.InImage(*pixel);
      }
      fully_visible += all ? 1 : 0;
    }
  }
  EXPECT_GE(found, 0.9 * fully_visible);
  for (const WandObservation& observation : report.observations) {
    const core::Camera& camera = rig.cameras[observation.camera.value()];
    for (int m = 0; m < 3; ++m) {
      const Eigen::Vector2d exact =
          *camera.ProjectToPixel(trajectories.At(static_cast<int>(observation.frame), m).p_in_world);
      EXPECT_LT((observation.marker_px[m] - exact).norm(), 1.0) << camera.name << " frame " << observation.frame;
    }
  }
}

TEST(DetectWand, RejectsAFrameOfAnUnknownCamera) {
  const core::Rig rig = synthetic::GenerateRig({}, 1);
  core::CameraFrame frame;
  frame.camera = core::CameraId(42);
  const std::vector<core::CameraFrame> frames = {frame};
  EXPECT_THAT([&] { DetectWand(rig.cameras, test_scene::ToCalibrationWand(synthetic::MakeWand3()), frames); },
              testing::ThrowsMessage<core::Error>(testing::HasSubstr("camera id 42")));
}

}  // namespace
}  // namespace opticap::calib
