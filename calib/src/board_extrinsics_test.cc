// Rig extrinsics from boards seen by several cameras at once, on synthetic
// rigs: the true corners of every view a camera sees whole plus Gaussian
// noise, the true intrinsics, against the true poses in the gauge camera's
// frame.

#include "opticap/calib/board_extrinsics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "opticap/core/calibration_board.h"
#include "opticap/core/error.h"
#include "opticap/synthetic/board_poses.h"
#include "opticap/synthetic/board_rendering.h"
#include "opticap/synthetic/rig_generator.h"
#include "opticap/synthetic/seeded_random.h"

namespace opticap::calib {
namespace {

constexpr double kNoise_px = 0.05;

struct Scene {
  core::Rig truth;
  std::vector<core::Camera> cameras;              // truth with poses scrambled (ignored)
  std::vector<std::vector<BoardView>> views;      // per camera
};

// Rig `seed` (8 cameras) and `shared_views` board poses held in the volume
// (synthetic::GenerateBoardViews), each seen by two cameras or more; every
// camera that sees a pose whole gets its visible corners with noise.
Scene MakeScene(std::uint64_t seed, int shared_views, int views_per_camera = 0, double noise_px = kNoise_px) {
  Scene scene;
  synthetic::RigOptions rig_options;
  scene.truth = synthetic::GenerateRig(rig_options, seed);
  const core::CalibrationBoard board;  // the default AprilGrid
  synthetic::BoardPoseOptions pose_options;
  pose_options.views_per_camera = views_per_camera;
  pose_options.shared_views = shared_views;
  synthetic::SeededRandom pose_random(seed);
  const std::vector<synthetic::BoardView> poses =
      synthetic::GenerateBoardViews(scene.truth, board, pose_options, pose_random);
  const std::vector<core::BoardCorner> corners = board.Corners();
  scene.views.resize(scene.truth.cameras.size());
  for (std::size_t c = 0; c < scene.truth.cameras.size(); ++c) {
    core::Camera camera = scene.truth.cameras[c];
    camera.cam_from_world = core::Rigid3{Eigen::Quaterniond(0.0, 1.0, 0.0, 0.0), Eigen::Vector3d(5.0, -3.0, 1.0)};
    scene.cameras.push_back(camera);
  }
  for (std::size_t k = 0; k < poses.size(); ++k) {
    for (const core::CameraId id : poses[k].camera_ids) {
      const core::Camera& camera = scene.truth.cameras[static_cast<std::size_t>(id.value())];
      synthetic::SeededRandom noise = synthetic::SeededRandom(seed).Fork(1000 * (k + 1) + id.value());
      const auto projected = synthetic::ProjectBoardCorners(camera, board, poses[k].world_from_board);
      BoardView view;
      view.frame = static_cast<std::int64_t>(k);
      view.source = camera.name + " view " + std::to_string(k);
      for (std::size_t i = 0; i < projected.size(); ++i) {
        if (!projected[i].visible) continue;
        view.corner_index.push_back(static_cast<int>(i));
        view.p_in_board.push_back(corners[i].p_in_board);
        view.position_px.push_back(projected[i].uv_px + noise_px * Eigen::Vector2d(noise.Normal(), noise.Normal()));
      }
      scene.views[static_cast<std::size_t>(id.value())].push_back(std::move(view));
    }
  }
  return scene;
}

// Errors of each non-gauge camera against the truth mapped into the gauge
// camera's frame: orientation as the rotation vector of
// R_estimated R_trueᵀ (camera frame), centre in the rig frame.
struct PoseErrors {
  std::vector<Eigen::Vector3d> orientation_rad;
  std::vector<Eigen::Vector3d> centre_m;
  std::vector<Eigen::Vector3d> orientation_sigma_rad;
  std::vector<Eigen::Vector3d> centre_sigma_m;
};

PoseErrors ErrorsOf(const Scene& scene, const BoardExtrinsicsReport& report) {
  PoseErrors errors;
  const core::Camera* gauge = scene.truth.Find(report.gauge_camera);
  EXPECT_NE(gauge, nullptr);
  const core::Rigid3 world_from_rig = gauge->cam_from_world.Inverse();
  for (std::size_t c = 1; c < report.cameras.size(); ++c) {
    const BoardExtrinsicsCamera& camera = report.cameras[c];
    const core::Camera* truth = scene.truth.Find(camera.name);
    const core::Rigid3 true_cam_from_rig = truth->cam_from_world * world_from_rig;
    const Eigen::AngleAxisd turn(camera.cam_from_rig.rotation * true_cam_from_rig.rotation.conjugate());
    errors.orientation_rad.push_back(turn.angle() * turn.axis());
    const Eigen::Vector3d centre = -(camera.cam_from_rig.rotation.conjugate() * camera.cam_from_rig.translation);
    const Eigen::Vector3d true_centre = -(true_cam_from_rig.rotation.conjugate() * true_cam_from_rig.translation);
    errors.centre_m.push_back(centre - true_centre);
    errors.orientation_sigma_rad.push_back(camera.covariance.diagonal().head<3>().cwiseSqrt());
    errors.centre_sigma_m.push_back(camera.covariance.diagonal().tail<3>().cwiseSqrt());
  }
  return errors;
}

struct Figures {
  double centre_rms_mm = 0.0;
  double centre_max_mm = 0.0;
  double orientation_max_deg = 0.0;
  Eigen::Vector3d orientation_z_rms = Eigen::Vector3d::Zero();  // (error / σ) RMS per camera axis
  Eigen::Vector3d centre_z_rms = Eigen::Vector3d::Zero();       // per rig axis
  double rms_px = 0.0;
  int frames = 0;
};

Figures Measure(int shared_views, int views_per_camera = 0, const BoardExtrinsicsOptions& options = {}) {
  Figures figures;
  double centre_squared = 0.0;
  int count = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Scene scene = MakeScene(seed, shared_views, views_per_camera);
    const BoardExtrinsicsReport report = CalibrateBoardExtrinsics(scene.cameras, scene.views, options);
    EXPECT_TRUE(report.covariance_computed);
    EXPECT_EQ(report.gauge_camera, "cam00");
    figures.rms_px = std::max(figures.rms_px, report.image_rms_px);
    figures.frames += report.frames_used;
    const PoseErrors errors = ErrorsOf(scene, report);
    for (std::size_t c = 0; c < errors.centre_m.size(); ++c) {
      const double centre_mm = 1e3 * errors.centre_m[c].norm();
      centre_squared += centre_mm * centre_mm;
      ++count;
      figures.centre_max_mm = std::max(figures.centre_max_mm, centre_mm);
      figures.orientation_max_deg =
          std::max(figures.orientation_max_deg, errors.orientation_rad[c].norm() * 180.0 / std::numbers::pi);
      figures.orientation_z_rms +=
          errors.orientation_rad[c].cwiseQuotient(errors.orientation_sigma_rad[c]).cwiseAbs2();
      figures.centre_z_rms += errors.centre_m[c].cwiseQuotient(errors.centre_sigma_m[c]).cwiseAbs2();
    }
  }
  figures.centre_rms_mm = std::sqrt(centre_squared / count);
  figures.orientation_z_rms = (figures.orientation_z_rms / count).cwiseSqrt();
  figures.centre_z_rms = (figures.centre_z_rms / count).cwiseSqrt();
  std::printf(
      "%d shared views, %d intrinsics views per camera, seeds 1..3: centre RMS %.3f mm, max %.3f mm; orientation max %.4f deg; "
      "error/sigma RMS orientation (%.2f %.2f %.2f) centre (%.2f %.2f %.2f); image RMS <= %.4f px; %d frames\n",
      shared_views, views_per_camera, figures.centre_rms_mm, figures.centre_max_mm, figures.orientation_max_deg,
      figures.orientation_z_rms.x(), figures.orientation_z_rms.y(), figures.orientation_z_rms.z(),
      figures.centre_z_rms.x(), figures.centre_z_rms.y(), figures.centre_z_rms.z(), figures.rms_px, figures.frames);
  return figures;
}

void ExpectHonestSigma(const Figures& figures) {
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_GT(figures.orientation_z_rms[axis], 0.5) << "axis " << axis;
    EXPECT_LT(figures.orientation_z_rms[axis], 2.0) << "axis " << axis;
    EXPECT_GT(figures.centre_z_rms[axis], 0.5) << "axis " << axis;
    EXPECT_LT(figures.centre_z_rms[axis], 2.0) << "axis " << axis;
  }
}

TEST(BoardExtrinsicsTest, RecoversRigFromTwentySharedViews) {
  const Figures figures = Measure(20);
  EXPECT_LT(figures.centre_rms_mm, 1.0);
  EXPECT_LT(figures.centre_max_mm, 2.0);
  EXPECT_LT(figures.orientation_max_deg, 0.02);
  EXPECT_LT(figures.rms_px, 1.2 * kNoise_px);
  ExpectHonestSigma(figures);
}

// 40 shared views reach centres within 0.5 mm RMS, 1 mm at most and
// orientations within 0.01° (20 do not: docs/calibration.md).
TEST(BoardExtrinsicsTest, RecoversRigWithinTargetsFromFortySharedViews) {
  const Figures figures = Measure(40);
  EXPECT_LT(figures.centre_rms_mm, 0.5);
  EXPECT_LT(figures.centre_max_mm, 1.0);
  EXPECT_LT(figures.orientation_max_deg, 0.01);
  ExpectHonestSigma(figures);
}

TEST(BoardExtrinsicsTest, SameRigWhateverTheOrderAndThreads) {
  const Scene scene = MakeScene(2, 20);
  BoardExtrinsicsOptions options;
  options.compute_covariance = false;
  const BoardExtrinsicsReport reference = CalibrateBoardExtrinsics(scene.cameras, scene.views, options);

  std::vector<core::Camera> cameras(scene.cameras.rbegin(), scene.cameras.rend());
  std::vector<std::vector<BoardView>> views(scene.views.rbegin(), scene.views.rend());
  for (std::vector<BoardView>& list : views) std::reverse(list.begin(), list.end());
  options.threads = 2;
  const BoardExtrinsicsReport shuffled = CalibrateBoardExtrinsics(cameras, views, options);

  ASSERT_EQ(reference.cameras.size(), shuffled.cameras.size());
  for (std::size_t c = 0; c < reference.cameras.size(); ++c) {
    const BoardExtrinsicsCamera& a = reference.cameras[c];
    const BoardExtrinsicsCamera& b = shuffled.cameras[c];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.id, b.id);
    EXPECT_LT((a.cam_from_rig.translation - b.cam_from_rig.translation).norm(), 1e-9) << a.name;
    EXPECT_LT(a.cam_from_rig.rotation.angularDistance(b.cam_from_rig.rotation), 1e-9) << a.name;
    EXPECT_EQ(a.corners_used, b.corners_used) << a.name;
  }
  EXPECT_EQ(reference.cameras[0].cam_from_rig.translation.norm(), 0.0);
}

TEST(BoardExtrinsicsTest, RejectsCornersFarOff) {
  Scene scene = MakeScene(1, 12);
  synthetic::SeededRandom random(77);
  int corrupted = 0;
  for (std::vector<BoardView>& list : scene.views) {
    for (BoardView& view : list) {
      for (Eigen::Vector2d& pixel : view.position_px) {
        if (random.Uniform() < 0.01) {
          const double angle = random.Uniform(0.0, 2.0 * std::numbers::pi);
          pixel += random.Uniform(3.0, 20.0) * Eigen::Vector2d(std::cos(angle), std::sin(angle));
          ++corrupted;
        }
      }
    }
  }
  const BoardExtrinsicsReport report = CalibrateBoardExtrinsics(scene.cameras, scene.views);
  EXPECT_GE(report.corners_rejected, corrupted * 9 / 10);
  EXPECT_LT(report.image_rms_px, 1.2 * kNoise_px);
  const PoseErrors errors = ErrorsOf(scene, report);
  for (std::size_t c = 0; c < errors.centre_m.size(); ++c) {
    EXPECT_LT(errors.centre_m[c].norm(), 3e-3) << report.cameras[c + 1].name;
    EXPECT_LT(errors.orientation_rad[c].norm(), 0.05 * std::numbers::pi / 180.0) << report.cameras[c + 1].name;
  }
}

double CentreRms_mm(const PoseErrors& errors) {
  double squared = 0.0;
  for (const Eigen::Vector3d& error : errors.centre_m) squared += 1e6 * error.squaredNorm();
  return std::sqrt(squared / static_cast<double>(errors.centre_m.size()));
}

TEST(BoardExtrinsicsTest, RefinesIntrinsicsWithPriors) {
  // Focal lengths and principal points off by 2 px (what a poor board
  // calibration leaves), with a prior of that σ: refined, they move towards
  // the truth and the poses improve on those with the intrinsics held.
  constexpr double kOffset_px = 2.0;
  Scene scene = MakeScene(3, 20);
  BoardExtrinsicsOptions options;
  options.refine_intrinsics = true;
  for (core::Camera& camera : scene.cameras) {
    IntrinsicPrior prior;
    prior.camera = camera.name;
    prior.names = {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3"};
    prior.covariance = Eigen::VectorXd::Constant(9, 1e-8).asDiagonal();
    prior.covariance.topLeftCorner<4, 4>() = Eigen::Matrix4d::Identity() * kOffset_px * kOffset_px;
    camera.intrinsics.fx_px += kOffset_px;
    camera.intrinsics.fy_px += kOffset_px;
    camera.intrinsics.cx_px -= kOffset_px;
    camera.intrinsics.cy_px += kOffset_px;
    prior.mean.resize(9);
    prior.mean << camera.intrinsics.fx_px, camera.intrinsics.fy_px, camera.intrinsics.cx_px, camera.intrinsics.cy_px,
        camera.distortion.k1, camera.distortion.k2, camera.distortion.p1, camera.distortion.p2, camera.distortion.k3;
    prior.pixel_sigma_px = kNoise_px;
    options.intrinsic_priors.push_back(prior);
  }
  const BoardExtrinsicsReport held = CalibrateBoardExtrinsics(scene.cameras, scene.views);
  const BoardExtrinsicsReport refined = CalibrateBoardExtrinsics(scene.cameras, scene.views, options);
  double focal_error_px = 0.0, centre_error_px = 0.0;
  for (const BoardExtrinsicsCamera& camera : refined.cameras) {
    const core::Camera* truth = scene.truth.Find(camera.name);
    focal_error_px += std::abs(camera.camera.intrinsics.fx_px - truth->intrinsics.fx_px) / refined.cameras.size();
    centre_error_px += std::abs(camera.camera.intrinsics.cx_px - truth->intrinsics.cx_px) / refined.cameras.size();
    EXPECT_EQ(camera.camera.cam_from_world.translation, camera.cam_from_rig.translation);
  }
  const double held_mm = CentreRms_mm(ErrorsOf(scene, held));
  const double refined_mm = CentreRms_mm(ErrorsOf(scene, refined));
  std::printf("intrinsics %.1f px off: mean |fx error| %.3f px, |cx error| %.3f px after refinement; centre RMS "
              "%.3f mm held, %.3f mm refined; image RMS %.4f px held, %.4f px refined\n",
              kOffset_px, focal_error_px, centre_error_px, held_mm, refined_mm, held.image_rms_px,
              refined.image_rms_px);
  EXPECT_LT(focal_error_px, 0.5 * kOffset_px);
  EXPECT_LT(centre_error_px, 0.5 * kOffset_px);
  EXPECT_LT(refined_mm, held_mm);
  EXPECT_LT(refined.image_rms_px, 1.1 * kNoise_px);
  EXPECT_GT(held.image_rms_px, refined.image_rms_px);
}

std::string ErrorOf(const Scene& scene) {
  try {
    CalibrateBoardExtrinsics(scene.cameras, scene.views);
  } catch (const core::Error& error) {
    return error.what();
  }
  return "";
}

TEST(BoardExtrinsicsTest, NamesACameraSharingNoFrame) {
  Scene scene = MakeScene(1, 20);
  for (BoardView& view : scene.views[5]) view.frame += 100000;
  const std::string message = ErrorOf(scene);
  EXPECT_NE(message.find("cam05"), std::string::npos) << message;
  EXPECT_NE(message.find("shares no board frame"), std::string::npos) << message;
}

TEST(BoardExtrinsicsTest, NamesACameraWithoutUsableViews) {
  Scene scene = MakeScene(1, 20);
  for (BoardView& view : scene.views[3]) {
    view.corner_index.resize(5);
    view.p_in_board.resize(5);
    view.position_px.resize(5);
  }
  const std::string message = ErrorOf(scene);
  EXPECT_NE(message.find("cam03"), std::string::npos) << message;
  EXPECT_NE(message.find("none of its"), std::string::npos) << message;
}

TEST(BoardExtrinsicsTest, NamesTheCamerasApart) {
  // cam00..cam03 see frames only among themselves, cam04..cam07 others.
  Scene scene = MakeScene(1, 20);
  for (std::size_t c = 0; c < scene.views.size(); ++c) {
    for (BoardView& view : scene.views[c]) view.frame += c < 4 ? 0 : 100000;
  }
  const std::string message = ErrorOf(scene);
  EXPECT_NE(message.find("cam04: shares no board frame with any of cam00, cam01, cam02, cam03"), std::string::npos)
      << message;
}

TEST(BoardExtrinsicsTest, ChecksOptionsAndInput) {
  BoardExtrinsicsOptions options;
  options.min_corners_per_view = 2;
  EXPECT_THROW(options.Check(), core::Error);
  options = {};
  options.loss_scale_px = 0.0;
  EXPECT_THROW(options.Check(), core::Error);
  options = {};
  options.threads = 0;
  EXPECT_THROW(options.Check(), core::Error);
  options = {};
  EXPECT_NO_THROW(options.Check());

  Scene scene = MakeScene(1, 20);
  scene.views.pop_back();
  EXPECT_THROW(CalibrateBoardExtrinsics(scene.cameras, scene.views), core::Error);
  scene = MakeScene(1, 20);
  scene.views[2].push_back(scene.views[2].front());
  const std::string message = ErrorOf(scene);
  EXPECT_NE(message.find("cam02: frame"), std::string::npos) << message;
}

// The figures of docs/calibration.md for more board poses; slow, run by
// hand with --gtest_also_run_disabled_tests.
TEST(BoardExtrinsicsTest, DISABLED_AccuracyAgainstSharedViews) {
  for (const int shared_views : {20, 25, 30, 35, 40, 80, 160}) Measure(shared_views);
  // The default synthetic::BoardPoseOptions: each camera's own 20 views as
  // well, some of which other cameras see whole.
  Measure(20, 20);
}

}  // namespace
}  // namespace opticap::calib
