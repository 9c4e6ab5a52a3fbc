#include "opticap/calib/floor_board_calibration.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "opticap/core/error.h"
#include "opticap/synthetic/board_rendering.h"
#include "opticap/synthetic/rig_generator.h"

namespace opticap::calib {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// An arbitrary rig frame: where a wand calibration leaves the rig.
core::Rigid3 SomeRigFromWorld() {
  return {Eigen::Quaterniond(Eigen::AngleAxisd(2.1, Eigen::Vector3d(0.3, -1.0, 0.5).normalized())),
          Eigen::Vector3d(0.4, -2.0, 5.0)};
}

std::vector<core::Camera> CamerasInRig(const core::Rig& truth, const core::Rigid3& rig_from_world) {
  std::vector<core::Camera> cameras = truth.cameras;
  for (core::Camera& camera : cameras) camera.cam_from_world = camera.cam_from_world * rig_from_world.Inverse();
  return cameras;
}

// Each camera's view of the board lying on the floor, its board frame the
// world's: the true pixels of the visible corners plus Gaussian noise.
std::vector<std::vector<BoardView>> FloorViews(const core::Rig& truth, const core::CalibrationBoard& board,
                                               double noise_px, std::uint32_t seed) {
  std::mt19937 random(seed);
  std::normal_distribution<double> noise(0.0, noise_px);
  const std::vector<core::BoardCorner> corners = board.Corners();
  std::vector<std::vector<BoardView>> views(truth.cameras.size());
  for (std::size_t c = 0; c < truth.cameras.size(); ++c) {
    BoardView view;
    view.source = truth.cameras[c].name;
    const std::vector<synthetic::ProjectedCorner> projected =
        synthetic::ProjectBoardCorners(truth.cameras[c], board, core::Rigid3::Identity());
    for (std::size_t i = 0; i < projected.size(); ++i) {
      if (!projected[i].visible) continue;
      view.corner_index.push_back(static_cast<int>(i));
      view.p_in_board.push_back(corners[i].p_in_board);
      view.position_px.push_back(projected[i].uv_px + Eigen::Vector2d(noise(random), noise(random)));
    }
    if (view.CornerCount() > 0) views[c].push_back(view);
  }
  return views;
}

struct WorldError {
  double tilt_deg = 0.0, yaw_deg = 0.0, origin_mm = 0.0;
};

// world'_from_world = board_from_rig · rig_from_world: the identity when exact.
WorldError ErrorOf(const core::Rigid3& board_from_rig, const core::Rigid3& rig_from_world) {
  const core::Rigid3 error = board_from_rig * rig_from_world;
  WorldError out;
  const Eigen::Vector3d z = error.rotation * Eigen::Vector3d::UnitZ();
  out.tilt_deg = kRadToDeg * std::acos(std::clamp(z.z(), -1.0, 1.0));
  const Eigen::Vector3d x = error.rotation * Eigen::Vector3d::UnitX();
  out.yaw_deg = kRadToDeg * std::abs(std::atan2(x.y(), x.x()));
  out.origin_mm = 1e3 * error.translation.norm();
  return out;
}

TEST(CalibrateFloorFromBoard, RecoversTheBoardOnTheFloor) {
  const core::CalibrationBoard board;  // the default 6 x 8 tag36h11 AprilGrid, 80 mm tags
  const core::Rigid3 rig_from_world = SomeRigFromWorld();
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const core::Rig truth = synthetic::GenerateRig({}, seed);
    const std::vector<std::vector<BoardView>> views = FloorViews(truth, board, 0.05, seed);
    const FloorBoardCalibrationReport report =
        CalibrateFloorFromBoard(CamerasInRig(truth, rig_from_world), board, views);
    const WorldError error = ErrorOf(report.board_from_rig, rig_from_world);
    std::printf("seed %u: %d cameras, %d corners, rms %.4f px; tilt %.5f deg (sigma %.5f), yaw %.5f deg (sigma "
                "%.5f), origin %.4f mm (sigma %.4f %.4f %.4f)\n",
                seed, report.cameras_used, report.corners_used, report.image_rms_px, error.tilt_deg,
                kRadToDeg * report.tilt_sigma_rad, error.yaw_deg, kRadToDeg * report.yaw_sigma_rad, error.origin_mm,
                1e3 * report.origin_sigma_m.x(), 1e3 * report.origin_sigma_m.y(), 1e3 * report.origin_sigma_m.z());
    EXPECT_EQ(report.cameras_used, static_cast<int>(truth.cameras.size()));
    EXPECT_EQ(report.corners_rejected, 0);
    EXPECT_NEAR(report.image_rms_px, 0.05 * std::sqrt(2.0), 0.005);  // the norm of a 2-D residual
    // Measured over seeds 1..3: tilt 0.0022-0.0025°, yaw 0.0001-0.0026°,
    // origin 0.004-0.036 mm.
    EXPECT_LT(error.tilt_deg, 0.003);
    EXPECT_LT(error.yaw_deg, 0.003);
    EXPECT_LT(error.origin_mm, 0.04);
    // The reported sigmas are of the size of the errors.
    EXPECT_LT(error.tilt_deg, 4.0 * kRadToDeg * report.tilt_sigma_rad);
    EXPECT_LT(error.origin_mm, 4.0e3 * report.origin_sigma_m.norm());
  }
}

TEST(CalibrateFloorFromBoard, RejectsOutliers) {
  const core::CalibrationBoard board;
  const core::Rig truth = synthetic::GenerateRig({}, 2);
  std::vector<std::vector<BoardView>> views = FloorViews(truth, board, 0.05, 7);
  // Five corners of one camera mislocated by 5 px.
  std::size_t camera = 0;
  while (views[camera].empty()) ++camera;
  for (int i = 0; i < 5; ++i) views[camera][0].position_px[static_cast<std::size_t>(3 * i)] += Eigen::Vector2d(5.0, -3.0);
  const FloorBoardCalibrationReport report = CalibrateFloorFromBoard(truth.cameras, board, views);
  EXPECT_EQ(report.corners_rejected, 5);
  EXPECT_EQ(report.cameras[camera].corners_used, report.cameras[camera].corners_found - 5);
  const WorldError error = ErrorOf(report.board_from_rig, core::Rigid3::Identity());
  EXPECT_LT(error.tilt_deg, 0.003);
  EXPECT_LT(error.origin_mm, 0.04);
}

TEST(CalibrateFloorFromBoard, FailsWhenNoCameraSeesTheBoard) {
  const core::CalibrationBoard board;
  const core::Rig truth = synthetic::GenerateRig({}, 1);
  const std::vector<std::vector<BoardView>> none(truth.cameras.size());
  EXPECT_THAT([&] { CalibrateFloorFromBoard(truth.cameras, board, none); },
              testing::ThrowsMessage<core::Error>(testing::HasSubstr("no camera found 8 corners")));
  // Too few corners in every camera.
  std::vector<std::vector<BoardView>> few = FloorViews(truth, board, 0.05, 1);
  for (std::vector<BoardView>& views : few) {
    for (BoardView& view : views) {
      view.p_in_board.resize(3);
      view.position_px.resize(3);
      view.corner_index.resize(3);
    }
  }
  EXPECT_THAT([&] { CalibrateFloorFromBoard(truth.cameras, board, few); },
              testing::ThrowsMessage<core::Error>(testing::HasSubstr("no camera found")));
  // Views for another number of cameras.
  const std::vector<std::vector<BoardView>> short_list(2);
  EXPECT_THAT([&] { CalibrateFloorFromBoard(truth.cameras, board, short_list); },
              testing::ThrowsMessage<core::Error>(testing::HasSubstr("2 cameras' views for")));
}

TEST(FloorBoardCalibrationOptions, CheckNamesTheOption) {
  FloorBoardCalibrationOptions options;
  options.huber_px = 0.0;
  EXPECT_THAT([&] { options.Check(); }, testing::ThrowsMessage<core::Error>(testing::HasSubstr("huber_px")));
}

// How long, in pixels, the shortest tag edge of the default board lying at
// the world's origin is in each camera of the default rig: libapriltag
// needs about 11-12 px (synthetic/board_poses.h, min_tag_px).
TEST(CalibrateFloorFromBoard, TagSizesOfABoardOnTheFloor) {
  for (const double tag_size_m : {0.08, 0.14, 0.18}) {
    core::CalibrationBoard board;
    if (tag_size_m != board.tag_size_m) {
      board.rows = 5;
      board.cols = 7;
      board.tag_size_m = tag_size_m;
    }
    const core::Rig truth = synthetic::GenerateRig({}, 1);
    double smallest = std::numeric_limits<double>::infinity();
    for (const core::Camera& camera : truth.cameras) {
      const std::vector<synthetic::ProjectedCorner> projected =
          synthetic::ProjectBoardCorners(camera, board, core::Rigid3::Identity());
      for (std::size_t tag = 0; tag + 3 < projected.size(); tag += 4) {
        for (int k = 0; k < 4; ++k) {
          const Eigen::Vector2d& a = projected[tag + static_cast<std::size_t>(k)].uv_px;
          const Eigen::Vector2d& b = projected[tag + static_cast<std::size_t>((k + 1) % 4)].uv_px;
          if (a.allFinite() && b.allFinite()) smallest = std::min(smallest, (a - b).norm());
        }
      }
    }
    std::printf("%d x %d board, %.0f mm tags on the floor: shortest tag edge %.1f px\n", board.rows, board.cols,
                1e3 * tag_size_m, smallest);
    if (tag_size_m == 0.08) {
      EXPECT_LT(smallest, 12.0);  // too small to detect reliably
    } else {
      EXPECT_GT(smallest, 12.0);
    }
  }
}

}  // namespace
}  // namespace opticap::calib
