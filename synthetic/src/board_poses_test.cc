#include "opticap/synthetic/board_poses.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "opticap/core/error.h"
#include "opticap/synthetic/board_rendering.h"
#include "opticap/synthetic/rig_generator.h"

namespace opticap::synthetic {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A board as large as a mocap rig needs for views shared by two cameras
// 4-7 m away: 6 x 8 tags of 0.16 m (1.6 m x 1.2 m).
core::CalibrationBoard LargeBoard() {
  core::CalibrationBoard board;
  board.tag_size_m = 0.16;
  return board;
}

bool Contains(const std::vector<core::CameraId>& ids, core::CameraId id) {
  return std::find(ids.begin(), ids.end(), id) != ids.end();
}

double TiltDeg(const core::Camera& camera, const core::CalibrationBoard& board, const core::Rigid3& world_from_board) {
  const Eigen::Vector2d centre = 0.5 * (board.SheetMin_m() + board.SheetMax_m());
  const Eigen::Vector3d centre_in_world = world_from_board * Eigen::Vector3d(centre.x(), centre.y(), 0.0);
  const Eigen::Vector3d normal = world_from_board.rotation * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d to_camera = (camera.CentreInWorld() - centre_in_world).normalized();
  return std::acos(std::clamp(normal.dot(to_camera), -1.0, 1.0)) * 180.0 / kPi;
}

class BoardPosesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    rig_ = GenerateRig(RigOptions{}, 7);
    SeededRandom random(11);
    views_ = GenerateBoardViews(rig_, board_, options_, random);
  }

  core::Rig rig_;
  core::CalibrationBoard board_ = LargeBoard();
  BoardPoseOptions options_;
  std::vector<BoardView> views_;
};

TEST_F(BoardPosesTest, EveryCameraGetsItsIntrinsicsViews) {
  const int cameras = static_cast<int>(rig_.cameras.size());
  ASSERT_EQ(views_.size(), static_cast<std::size_t>(cameras * options_.views_per_camera + options_.shared_views));
  for (int c = 0; c < cameras; ++c) {
    const core::Camera& camera = rig_.cameras[static_cast<std::size_t>(c)];
    double min_tilt = 90.0, max_tilt = 0.0, min_distance = 1e9, max_distance = 0.0;
    for (int k = 0; k < options_.views_per_camera; ++k) {
      const BoardView& view = views_[static_cast<std::size_t>(c * options_.views_per_camera + k)];
      EXPECT_TRUE(Contains(view.camera_ids, camera.id)) << camera.name << " view " << k;
      EXPECT_TRUE(std::is_sorted(view.camera_ids.begin(), view.camera_ids.end()));
      for (const ProjectedCorner& corner : ProjectBoardCorners(camera, board_, view.world_from_board)) {
        EXPECT_TRUE(corner.visible);
      }
      const double tilt = TiltDeg(camera, board_, view.world_from_board);
      EXPECT_LE(tilt, options_.max_tilt_deg + 1e-6);
      min_tilt = std::min(min_tilt, tilt);
      max_tilt = std::max(max_tilt, tilt);
      const double distance = (view.world_from_board.translation - camera.CentreInWorld()).norm();
      min_distance = std::min(min_distance, distance);
      max_distance = std::max(max_distance, distance);
      for (const Eigen::Vector2d& corner : {board_.SheetMin_m(), board_.SheetMax_m()}) {
        EXPECT_GE((view.world_from_board * Eigen::Vector3d(corner.x(), corner.y(), 0.0)).z(), 0.0);
      }
    }
    // Varied: tilts from near frontal to near the limit, distances over a
    // wide range.
    EXPECT_LT(min_tilt, 20.0) << camera.name;
    EXPECT_GT(max_tilt, 35.0) << camera.name;
    EXPECT_GT(max_distance / min_distance, 1.5) << camera.name;
  }
}

TEST_F(BoardPosesTest, IntrinsicsViewsCoverTheWholeImage) {
  // Corners of a camera's own views reach all nine cells of a 3 x 3 grid
  // over its image (so every quadrant), and each image corner's region (the
  // outer fifth of the image along both sides).
  for (std::size_t c = 0; c < rig_.cameras.size(); ++c) {
    const core::Camera& camera = rig_.cameras[c];
    const double w = camera.image_size.width_px;
    const double h = camera.image_size.height_px;
    bool cells[3][3] = {};
    bool image_corners[2][2] = {};
    for (int k = 0; k < options_.views_per_camera; ++k) {
      const BoardView& view = views_[c * static_cast<std::size_t>(options_.views_per_camera) + static_cast<std::size_t>(k)];
      for (const ProjectedCorner& corner : ProjectBoardCorners(camera, board_, view.world_from_board)) {
        const int cx = std::clamp(static_cast<int>(3.0 * corner.uv_px.x() / w), 0, 2);
        const int cy = std::clamp(static_cast<int>(3.0 * corner.uv_px.y() / h), 0, 2);
        cells[cy][cx] = true;
        const bool left = corner.uv_px.x() < 0.2 * w, right = corner.uv_px.x() > 0.8 * w;
        const bool top = corner.uv_px.y() < 0.2 * h, bottom = corner.uv_px.y() > 0.8 * h;
        if ((left || right) && (top || bottom)) image_corners[bottom ? 1 : 0][right ? 1 : 0] = true;
      }
    }
    for (int y = 0; y < 3; ++y) {
      for (int x = 0; x < 3; ++x) EXPECT_TRUE(cells[y][x]) << camera.name << " cell " << x << "," << y;
    }
    for (int y = 0; y < 2; ++y) {
      for (int x = 0; x < 2; ++x) EXPECT_TRUE(image_corners[y][x]) << camera.name << " image corner " << x << "," << y;
    }
  }
}

TEST_F(BoardPosesTest, SharedViewsAreSeenByTwoCamerasInsideTheVolume) {
  const std::size_t first_shared = rig_.cameras.size() * static_cast<std::size_t>(options_.views_per_camera);
  int most_cameras = 0;
  for (std::size_t v = first_shared; v < views_.size(); ++v) {
    const BoardView& view = views_[v];
    EXPECT_GE(view.camera_ids.size(), 2u) << "view " << v;
    most_cameras = std::max(most_cameras, static_cast<int>(view.camera_ids.size()));
    const Eigen::Vector2d centre = 0.5 * (board_.SheetMin_m() + board_.SheetMax_m());
    EXPECT_TRUE(options_.volume.Contains(view.world_from_board * Eigen::Vector3d(centre.x(), centre.y(), 0.0)));
    for (core::CameraId id : view.camera_ids) {
      const core::Camera& camera = rig_.cameras[static_cast<std::size_t>(id.value())];
      EXPECT_TRUE(CameraSeesBoard(camera, board_, view.world_from_board, options_));
      for (const ProjectedCorner& corner : ProjectBoardCorners(camera, board_, view.world_from_board)) {
        EXPECT_TRUE(corner.visible);
      }
    }
  }
  std::printf("[ views ] shared views: up to %d cameras see one board\n", most_cameras);
}

TEST(BoardPosesOptionsTest, SameSeedSameViews) {
  const core::Rig rig = GenerateRig(RigOptions{}, 3);
  BoardPoseOptions options;
  options.views_per_camera = 3;
  options.shared_views = 3;
  SeededRandom a(5), b(5);
  const std::vector<BoardView> first = GenerateBoardViews(rig, LargeBoard(), options, a);
  const std::vector<BoardView> second = GenerateBoardViews(rig, LargeBoard(), options, b);
  ASSERT_EQ(first.size(), second.size());
  for (std::size_t v = 0; v < first.size(); ++v) {
    EXPECT_EQ(first[v].world_from_board.translation, second[v].world_from_board.translation);
    EXPECT_EQ(first[v].world_from_board.rotation.coeffs(), second[v].world_from_board.rotation.coeffs());
    EXPECT_EQ(first[v].camera_ids, second[v].camera_ids);
  }
}

TEST(BoardPosesOptionsTest, DefaultBoardServesIntrinsicsOfTheDefaultRig) {
  const core::Rig rig = GenerateRig(RigOptions{}, 3);
  BoardPoseOptions options;
  options.shared_views = 0;
  SeededRandom random(1);
  const std::vector<BoardView> views = GenerateBoardViews(rig, core::CalibrationBoard{}, options, random);
  EXPECT_EQ(views.size(), rig.cameras.size() * static_cast<std::size_t>(options.views_per_camera));
}

TEST(BoardPosesOptionsTest, ImpossibleViewsAreReported) {
  const core::Rig rig = GenerateRig(RigOptions{}, 3);
  BoardPoseOptions options;
  options.views_per_camera = 0;
  options.max_attempts = 200;
  options.min_tag_px = 1000.0;  // no camera sees tags that large
  SeededRandom random(1);
  try {
    GenerateBoardViews(rig, LargeBoard(), options, random);
    FAIL() << "no error";
  } catch (const core::Error& error) {
    EXPECT_NE(std::string(error.what()).find("no two cameras"), std::string::npos) << error.what();
  }
  options = {};
  options.min_fill = 0.0;
  EXPECT_THROW(options.Check(), core::Error);
  options = {};
  options.max_tilt_deg = 95.0;
  EXPECT_THROW(options.Check(), core::Error);
}

}  // namespace
}  // namespace opticap::synthetic
