#include "opticap/calib/floor_calibration.h"

#include <cmath>
#include <numbers>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "opticap/core/error.h"
#include "opticap/synthetic/lframe.h"
#include "opticap/synthetic/rig_generator.h"
#include "wand_test_scene.h"

namespace opticap::calib {
namespace {

core::CalibrationLFrame CalibrationLFrameOf(const synthetic::LFrame& lframe) {
  core::CalibrationLFrame out;
  out.marker_names = lframe.marker_names;
  out.p_in_lframe = lframe.p_in_world;
  return out;
}

// An arbitrary rig frame: where a wand calibration leaves the rig.
core::Rigid3 SomeRigFromWorld() {
  return {Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -1.0, 0.5).normalized())),
          Eigen::Vector3d(0.4, -2.0, 5.0)};
}

std::vector<core::Camera> CamerasInRig(const core::Rig& truth, const core::Rigid3& rig_from_world) {
  std::vector<core::Camera> cameras = truth.cameras;
  for (core::Camera& camera : cameras) camera.cam_from_world = camera.cam_from_world * rig_from_world.Inverse();
  return cameras;
}

TEST(FitRigid, RecoversAKnownTransform) {
  const core::Rigid3 b_from_a = SomeRigFromWorld();
  const std::vector<Eigen::Vector3d> in_a = {{0, 0, 0}, {1, 0, 0}, {0, 2, 0}, {0.3, 0.1, 0.0}};
  std::vector<Eigen::Vector3d> in_b;
  for (const Eigen::Vector3d& p : in_a) in_b.push_back(b_from_a * p);
  const core::Rigid3 fit = FitRigid(in_a, in_b);
  EXPECT_LT(fit.rotation.angularDistance(b_from_a.rotation), 1e-12);
  EXPECT_LT((fit.translation - b_from_a.translation).norm(), 1e-12);
}

TEST(CalibrateFloor, PutsTheOriginAtTheCornerOnTheFloorDespiteGhosts) {
  const core::Rig truth = synthetic::GenerateRig({}, 3);
  const synthetic::LFrame lframe = synthetic::MakeLFrame(4);
  const core::Rigid3 rig_from_world = SomeRigFromWorld();
  // A steady stray marker on the floor besides the random ghosts.
  std::vector<Eigen::Vector3d> points = lframe.p_in_world;
  points.push_back({0.9, -0.6, 0.007});
  test_scene::ImagingOptions imaging;
  imaging.noise_px = 0.05;
  imaging.hide_fraction = 0.0;
  imaging.max_ghosts = 3;
  const std::vector<core::CameraFrame> frames =
      test_scene::ImagePoints(truth, std::vector<std::vector<Eigen::Vector3d>>(120, points), imaging, 5).frames;

  const FloorCalibrationReport report =
      CalibrateFloor(CamerasInRig(truth, rig_from_world), CalibrationLFrameOf(lframe), frames);
  // lframe_from_rig is world_from_rig.
  const core::Rigid3 error = report.lframe_from_rig * rig_from_world;
  EXPECT_LT(error.translation.norm(), 0.1e-3);
  EXPECT_LT(Eigen::AngleAxisd(error.rotation).angle() * 180.0 / std::numbers::pi, 0.005);
  EXPECT_LT(report.fit_rms_mm, 0.1);
  ASSERT_EQ(report.marker_frames.size(), 4u);
  for (int count : report.marker_frames) EXPECT_GE(count, 100);

  // The world rig puts each camera where the truth has it.
  const core::Rig world = RigInWorld(CamerasInRig(truth, rig_from_world), report.lframe_from_rig);
  for (std::size_t i = 0; i < truth.cameras.size(); ++i) {
    EXPECT_LT((world.cameras[i].CentreInWorld() - truth.cameras[i].CentreInWorld()).norm(), 1e-3)
        << truth.cameras[i].name;
  }
}

TEST(CalibrateFloor, TakesAThreeMarkerLFrame) {
  const core::Rig truth = synthetic::GenerateRig({}, 1);
  const synthetic::LFrame lframe = synthetic::MakeLFrame(3);
  test_scene::ImagingOptions imaging;
  imaging.noise_px = 0.05;
  imaging.hide_fraction = 0.0;
  const std::vector<core::CameraFrame> frames =
      test_scene::ImagePoints(truth, std::vector<std::vector<Eigen::Vector3d>>(60, lframe.p_in_world), imaging, 8)
          .frames;
  const FloorCalibrationReport report = CalibrateFloor(truth.cameras, CalibrationLFrameOf(lframe), frames);
  EXPECT_LT(report.lframe_from_rig.translation.norm(), 0.2e-3);
  EXPECT_LT(Eigen::AngleAxisd(report.lframe_from_rig.rotation).angle() * 180.0 / std::numbers::pi, 0.01);
}

TEST(CalibrateFloor, SaysHowManyMarkersItFoundWhenOneIsMissing) {
  const core::Rig truth = synthetic::GenerateRig({}, 1);
  synthetic::LFrame lframe = synthetic::MakeLFrame(4);
  std::vector<Eigen::Vector3d> points = lframe.p_in_world;
  points.pop_back();
  test_scene::ImagingOptions imaging;
  imaging.hide_fraction = 0.0;
  const std::vector<core::CameraFrame> frames =
      test_scene::ImagePoints(truth, std::vector<std::vector<Eigen::Vector3d>>(20, points), imaging, 8).frames;
  EXPECT_THAT([&] { CalibrateFloor(truth.cameras, CalibrationLFrameOf(lframe), frames); },
              testing::ThrowsMessage<core::Error>(
                  testing::HasSubstr("found 3 steady markers in 20 frames, the L-frame has 4")));
}

TEST(CalibrateFloor, RefusesTwoLFrames) {
  const core::Rig truth = synthetic::GenerateRig({}, 1);
  const synthetic::LFrame lframe = synthetic::MakeLFrame(3);
  std::vector<Eigen::Vector3d> points = lframe.p_in_world;
  for (const Eigen::Vector3d& p : lframe.p_in_world) points.push_back(p + Eigen::Vector3d(-0.8, -0.9, 0.0));
  test_scene::ImagingOptions imaging;
  imaging.hide_fraction = 0.0;
  imaging.noise_px = 0.05;
  const std::vector<core::CameraFrame> frames =
      test_scene::ImagePoints(truth, std::vector<std::vector<Eigen::Vector3d>>(20, points), imaging, 8).frames;
  EXPECT_THAT([&] { CalibrateFloor(truth.cameras, CalibrationLFrameOf(lframe), frames); },
              testing::ThrowsMessage<core::Error>(testing::HasSubstr("sets of markers have the L-frame's distances")));
}

}  // namespace
}  // namespace opticap::calib
