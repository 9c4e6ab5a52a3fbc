#include "opticap/calib/wand_calibration.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "opticap/calib/floor_calibration.h"
#include "opticap/core/error.h"
#include "opticap/synthetic/lframe.h"
#include "opticap/synthetic/rig_generator.h"
#include "opticap/synthetic/seeded_random.h"
#include "opticap/synthetic/wand.h"
#include "wand_test_scene.h"

namespace opticap::calib {
namespace {

using test_scene::ImagePoints;
using test_scene::ImagingOptions;

constexpr double kNoisePx = 0.1;

struct Scene {
  core::Rig truth;
  core::CalibrationWand wand;
  std::vector<core::CameraFrame> wand_frames;
  std::vector<core::CameraFrame> lframe_frames;
  int wrong_camera_frames = 0;
  std::vector<std::pair<core::CameraId, std::int64_t>> wrong;
};

Scene MakeScene(std::uint64_t seed, const synthetic::Wand& wand, int frame_count, int camera_count = 8) {
  Scene scene;
  synthetic::RigOptions rig_options;
  rig_options.camera_count = camera_count;
  scene.truth = synthetic::GenerateRig(rig_options, seed);
  scene.wand = test_scene::ToCalibrationWand(wand);
  synthetic::WandWaveOptions wave;
  wave.frame_count = frame_count;
  synthetic::SeededRandom random(seed);
  const core::MarkerTrajectories trajectories = synthetic::WaveWand(wand, wave, random);
  ImagingOptions imaging;
  imaging.noise_px = kNoisePx;
  imaging.wrong_fraction = 0.01;
  const test_scene::ImagedFrames imaged =
      ImagePoints(scene.truth, test_scene::PointsOf(trajectories), imaging, seed + 100);
  scene.wand_frames = imaged.frames;
  scene.wrong_camera_frames = imaged.wrong_camera_frames;
  scene.wrong = imaged.wrong;
  // The L-frame, still on the floor for 120 frames.
  const synthetic::LFrame lframe = synthetic::MakeLFrame(4);
  std::vector<std::vector<Eigen::Vector3d>> still(120, lframe.p_in_world);
  ImagingOptions lframe_imaging;
  // Still markers blur less than a moving wand: half its noise (with the
  // wand's 0.1 px, the L-frame's tilt error alone moves a camera 5 m away
  // by up to ~0.5 mm).
  lframe_imaging.noise_px = 0.5 * kNoisePx;
  lframe_imaging.hide_fraction = 0.0;
  scene.lframe_frames = ImagePoints(scene.truth, still, lframe_imaging, seed + 200).frames;
  return scene;
}

core::CalibrationLFrame CalibrationLFrameOf(const synthetic::LFrame& lframe) {
  core::CalibrationLFrame out;
  out.marker_names = lframe.marker_names;
  out.p_in_lframe = lframe.p_in_world;  // the synthetic world is the L-frame's
  return out;
}

double AngleDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return Eigen::AngleAxisd(a * b.conjugate()).angle() * 180.0 / std::numbers::pi;
}

struct Accuracy {
  double centre_rms_mm = 0.0;
  double centre_max_mm = 0.0;
  double orientation_max_deg = 0.0;
};

Accuracy CompareWorld(const core::Rig& truth, const core::Rig& estimate) {
  Accuracy accuracy;
  double squared = 0.0;
  for (const core::Camera& camera : estimate.cameras) {
    const core::Camera* true_camera = truth.Find(camera.name);
    const double error = 1e3 * (camera.CentreInWorld() - true_camera->CentreInWorld()).norm();
    squared += error * error;
    accuracy.centre_max_mm = std::max(accuracy.centre_max_mm, error);
    accuracy.orientation_max_deg = std::max(
        accuracy.orientation_max_deg, AngleDeg(camera.cam_from_world.rotation, true_camera->cam_from_world.rotation));
  }
  accuracy.centre_rms_mm = std::sqrt(squared / estimate.cameras.size());
  return accuracy;
}

// Camera centre errors in the gauge camera's frame divided by their
// predicted σ, and the orientation errors δ (cam_from_rig = Exp(δ) ·
// true cam_from_rig) divided by theirs.
void AddNormalisedErrors(const core::Rig& truth, const WandCalibrationReport& report,
                         std::vector<Eigen::Vector3d>* centres, std::vector<Eigen::Vector3d>* orientations) {
  const core::Camera* gauge = truth.Find(report.gauge_camera);
  for (std::size_t i = 1; i < report.cameras.size(); ++i) {
    const WandCameraCalibration& camera = report.cameras[i];
    const core::Camera* true_camera = truth.Find(camera.name);
    const Eigen::Vector3d true_centre = gauge->cam_from_world * true_camera->CentreInWorld();
    const Eigen::Vector3d estimate = camera.cam_from_rig.Inverse().translation;
    centres->push_back(((estimate - true_centre) * 1e3).cwiseQuotient(camera.centre_sigma_mm));
    const Eigen::Quaterniond true_cam_from_rig =
        true_camera->cam_from_world.rotation * gauge->cam_from_world.rotation.conjugate();
    const Eigen::AngleAxisd delta(camera.cam_from_rig.rotation * true_cam_from_rig.conjugate());
    const Eigen::Vector3d delta_deg = delta.angle() * delta.axis() * 180.0 / std::numbers::pi;
    orientations->push_back(delta_deg.cwiseQuotient(camera.orientation_sigma_deg));
  }
}

TEST(WandCalibration, ThreeMarkerWandMeetsTheAccuracyGoalsAndItsUncertaintyIsHonest) {
  std::vector<Eigen::Vector3d> normalised, normalised_orientation;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Scene scene = MakeScene(seed, synthetic::MakeWand3(), 600);
    const std::vector<core::Camera> cameras = test_scene::WithoutPoses(scene.truth);
    const WandCalibrationReport report = CalibrateWithWand(cameras, scene.wand, scene.wand_frames);
    ASSERT_EQ(report.cameras.size(), 8u);
    EXPECT_EQ(report.gauge_camera, "cam00");
    EXPECT_TRUE(report.covariance_computed);

    const std::vector<core::Camera> in_rig = CamerasInRig(report);
    const FloorCalibrationReport floor =
        CalibrateFloor(in_rig, CalibrationLFrameOf(synthetic::MakeLFrame(4)), scene.lframe_frames);
    const core::Rig world = RigInWorld(in_rig, floor.lframe_from_rig);
    const Accuracy accuracy = CompareWorld(scene.truth, world);
    std::printf(
        "seed %d: centre RMS %.3f mm, max %.3f mm, orientation max %.4f deg; image RMS %.4f px, sigma %.4f px, "
        "world RMS %.3f mm; length error mean %.4f SD %.4f max %.4f mm over %d frames; rejected %d (wrong %d); "
        "L-frame fit %.3f mm; iterations %d\n",
        static_cast<int>(seed), accuracy.centre_rms_mm, accuracy.centre_max_mm, accuracy.orientation_max_deg,
        report.image_rms_px, report.residual_sigma_px, report.world_rms_mm, report.length_error.mean_mm,
        report.length_error.sd_mm, report.length_error.max_abs_mm, report.length_error.frames,
        report.camera_frames_rejected, scene.wrong_camera_frames, floor.fit_rms_mm, report.iterations);
    EXPECT_LE(accuracy.centre_rms_mm, 0.5);
    EXPECT_LE(accuracy.centre_max_mm, 1.0);
    EXPECT_LE(accuracy.orientation_max_deg, 0.01);
    EXPECT_LE(std::abs(report.length_error.mean_mm), 0.05);
    EXPECT_LE(report.length_error.sd_mm, 0.3);
    EXPECT_NEAR(report.residual_sigma_px, kNoisePx, 0.1 * kNoisePx);
    // Every wrong wand the detection let through is rejected (those whose
    // middle marker moved by more than 1 px; a smaller move is within the
    // noise's reach), and few others.
    const WandDetectionReport detection = DetectWand(cameras, scene.wand, scene.wand_frames);
    int wrong_detected = 0;
    for (const WandObservation& observation : detection.observations) {
      const double shift_px = 0.02 * (observation.marker_px.back() - observation.marker_px.front()).norm();
      if (shift_px < 1.0) continue;
      wrong_detected +=
          std::count(scene.wrong.begin(), scene.wrong.end(), std::pair(observation.camera, observation.frame));
    }
    std::printf("  wrong wands detected %d, camera frames rejected %d\n", wrong_detected,
                report.camera_frames_rejected);
    EXPECT_GE(wrong_detected, 10);
    EXPECT_GE(report.camera_frames_rejected, wrong_detected);
    EXPECT_LE(report.camera_frames_rejected, wrong_detected + 20);
    for (const WandCameraCalibration& camera : report.cameras) {
      EXPECT_GT(camera.wand_frames_used, 100) << camera.name;
      EXPECT_LE(camera.image_rms_px, 1.1 * kNoisePx) << camera.name;
    }
    const std::size_t before = normalised.size();
    AddNormalisedErrors(scene.truth, report, &normalised, &normalised_orientation);
    double gauge_squared = 0.0;
    for (std::size_t i = before; i < normalised.size(); ++i) {
      gauge_squared += normalised[i].cwiseProduct(report.cameras[i - before + 1].centre_sigma_mm).squaredNorm();
    }
    std::printf("  in the gauge frame: centre RMS %.3f mm\n", std::sqrt(gauge_squared / (normalised.size() - before)));
  }
  for (int axis = 0; axis < 3; ++axis) {
    double squared = 0.0, squared_orientation = 0.0;
    for (const Eigen::Vector3d& e : normalised) squared += e[axis] * e[axis];
    for (const Eigen::Vector3d& e : normalised_orientation) squared_orientation += e[axis] * e[axis];
    const double rms = std::sqrt(squared / normalised.size());
    const double rms_orientation = std::sqrt(squared_orientation / normalised_orientation.size());
    std::printf("axis %d: RMS of error / sigma over %zu cameras: centre %.3f, orientation %.3f\n", axis,
                normalised.size(), rms, rms_orientation);
    EXPECT_GE(rms, 0.5) << "axis " << axis;
    EXPECT_LE(rms, 2.0) << "axis " << axis;
    EXPECT_GE(rms_orientation, 0.5) << "axis " << axis;
    EXPECT_LE(rms_orientation, 2.0) << "axis " << axis;
  }
}

TEST(WandCalibration, FiveMarkerWandMeetsTheAccuracyGoals) {
  const Scene scene = MakeScene(4, synthetic::MakeWand5(), 600);
  const std::vector<core::Camera> cameras = test_scene::WithoutPoses(scene.truth);
  const WandCalibrationReport report = CalibrateWithWand(cameras, scene.wand, scene.wand_frames);
  const std::vector<core::Camera> in_rig = CamerasInRig(report);
  const FloorCalibrationReport floor =
      CalibrateFloor(in_rig, CalibrationLFrameOf(synthetic::MakeLFrame(4)), scene.lframe_frames);
  const Accuracy accuracy = CompareWorld(scene.truth, RigInWorld(in_rig, floor.lframe_from_rig));
  std::printf(
      "5-marker wand: centre RMS %.3f mm, max %.3f mm, orientation max %.4f deg; sigma %.4f px; length error "
      "mean %.4f SD %.4f mm over %d frames\n",
      accuracy.centre_rms_mm, accuracy.centre_max_mm, accuracy.orientation_max_deg, report.residual_sigma_px,
      report.length_error.mean_mm, report.length_error.sd_mm, report.length_error.frames);
  EXPECT_LE(accuracy.centre_rms_mm, 0.5);
  EXPECT_LE(accuracy.centre_max_mm, 1.0);
  EXPECT_LE(accuracy.orientation_max_deg, 0.01);
  EXPECT_LE(std::abs(report.length_error.mean_mm), 0.05);
  EXPECT_LE(report.length_error.sd_mm, 0.3);
  EXPECT_NEAR(report.residual_sigma_px, kNoisePx, 0.1 * kNoisePx);
}

TEST(WandCalibration, GivesTheSameRigWhateverTheOrderOfCamerasAndFramesAndTheThreadCount) {
  const Scene scene = MakeScene(5, synthetic::MakeWand3(), 300);
  const std::vector<core::Camera> cameras = test_scene::WithoutPoses(scene.truth);
  WandCalibrationOptions options;
  options.compute_covariance = false;
  const WandCalibrationReport reference = CalibrateWithWand(cameras, scene.wand, scene.wand_frames, options);

  std::vector<core::Camera> shuffled_cameras = cameras;
  std::vector<core::CameraFrame> shuffled_frames = scene.wand_frames;
  synthetic::SeededRandom random(77);
  for (int i = static_cast<int>(shuffled_cameras.size()) - 1; i > 0; --i)
    std::swap(shuffled_cameras[i], shuffled_cameras[random.UniformInt(0, i)]);
  for (int i = static_cast<int>(shuffled_frames.size()) - 1; i > 0; --i)
    std::swap(shuffled_frames[i], shuffled_frames[random.UniformInt(0, i)]);
  options.threads = 2;
  const WandCalibrationReport shuffled = CalibrateWithWand(shuffled_cameras, scene.wand, shuffled_frames, options);

  ASSERT_EQ(shuffled.cameras.size(), reference.cameras.size());
  EXPECT_EQ(shuffled.wand_frames_used, reference.wand_frames_used);
  for (std::size_t i = 0; i < reference.cameras.size(); ++i) {
    EXPECT_EQ(shuffled.cameras[i].name, reference.cameras[i].name);
    const core::Rigid3& a = reference.cameras[i].cam_from_rig;
    const core::Rigid3& b = shuffled.cameras[i].cam_from_rig;
    EXPECT_LE((a.translation - b.translation).norm(), 1e-9) << reference.cameras[i].name;
    EXPECT_LE((a.rotation.coeffs() - b.rotation.coeffs()).norm(), 1e-9) << reference.cameras[i].name;
  }
}

TEST(WandCalibration, FreeIntrinsicsRecoverPerturbedFocalLengths) {
  const Scene scene = MakeScene(6, synthetic::MakeWand3(), 600);
  std::vector<core::Camera> cameras = test_scene::WithoutPoses(scene.truth);
  for (core::Camera& camera : cameras) {
    camera.intrinsics.fx_px *= 1.003;
    camera.intrinsics.fy_px *= 1.003;
  }
  WandCalibrationOptions options;
  options.refine_intrinsics = true;
  options.compute_covariance = false;
  const WandCalibrationReport report = CalibrateWithWand(cameras, scene.wand, scene.wand_frames, options);
  EXPECT_NEAR(report.residual_sigma_px, kNoisePx, 0.1 * kNoisePx);
  for (const WandCameraCalibration& camera : report.cameras) {
    const core::Camera* truth = scene.truth.Find(camera.name);
    // Started 0.3 % (about 3.6 px) off.
    EXPECT_NEAR(camera.camera.intrinsics.fx_px, truth->intrinsics.fx_px, 0.5) << camera.name;
    EXPECT_NEAR(camera.camera.intrinsics.fy_px, truth->intrinsics.fy_px, 0.5) << camera.name;
  }
}

TEST(WandCalibration, NamesACameraThatNeverSeesTheWand) {
  Scene scene = MakeScene(1, synthetic::MakeWand3(), 200);
  const core::CameraId hidden = scene.truth.Find("cam03")->id;
  for (core::CameraFrame& frame : scene.wand_frames) {
    if (frame.camera == hidden) frame.centroids.clear();
  }
  const std::vector<core::Camera> cameras = test_scene::WithoutPoses(scene.truth);
  EXPECT_THAT([&] { CalibrateWithWand(cameras, scene.wand, scene.wand_frames); },
              testing::ThrowsMessage<core::Error>(testing::AllOf(
                  testing::StartsWith("cam03: the wand was found in none"), testing::HasSubstr("wave the wand"))));
}

TEST(WandCalibration, NamesACameraThatNeverSeesTheWandTogetherWithAnother) {
  Scene scene = MakeScene(1, synthetic::MakeWand3(), 200);
  // Each frame's wand reaches one camera only.
  for (core::CameraFrame& frame : scene.wand_frames) {
    if (frame.frame % 8 != frame.camera.value()) frame.centroids.clear();
  }
  const std::vector<core::Camera> cameras = test_scene::WithoutPoses(scene.truth);
  EXPECT_THAT([&] { CalibrateWithWand(cameras, scene.wand, scene.wand_frames); },
              testing::ThrowsMessage<core::Error>(testing::AllOf(
                  testing::StartsWith("cam00: sees the wand with another camera in 0 frames, need at least 30"),
                  testing::HasSubstr("wave the wand where cam00 and its neighbours see it"))));
}

TEST(WandCalibration, NamesACameraThatSharesTooFewFrames) {
  Scene scene = MakeScene(1, synthetic::MakeWand3(), 200);
  const core::CameraId few = scene.truth.Find("cam05")->id;
  for (core::CameraFrame& frame : scene.wand_frames) {
    if (frame.camera == few && frame.frame >= 12) frame.centroids.clear();
  }
  const std::vector<core::Camera> cameras = test_scene::WithoutPoses(scene.truth);
  EXPECT_THAT(
      [&] { CalibrateWithWand(cameras, scene.wand, scene.wand_frames); },
      testing::ThrowsMessage<core::Error>(testing::AllOf(
          testing::StartsWith("cam05: sees the wand with another camera in"), testing::HasSubstr("need at least 30"))));
}

TEST(WandCalibration, RejectsBadOptions) {
  WandCalibrationOptions options;
  options.loss_scale_px = 0.0;
  EXPECT_THAT([&] { options.Check(); }, testing::ThrowsMessage<core::Error>(testing::HasSubstr("loss_scale_px")));
}

}  // namespace
}  // namespace opticap::calib
