#include "opticap/detect/board_detector.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include <filesystem>
#include <fstream>
#include <map>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "opticap/core/error.h"
#include "opticap/io/image_file.h"
#include "opticap/synthetic/board_rendering.h"
#include "opticap/synthetic/seeded_random.h"

namespace opticap::detect {
namespace {

constexpr double kPi = 3.14159265358979323846;

core::Camera SmallCamera(bool distortion) {
  core::Camera camera;
  camera.name = "small";
  camera.image_size = {640, 512};
  camera.intrinsics = {610.0, 612.0, 321.3, 254.8, 0.0};
  if (distortion) {
    camera.distortion.k1 = -0.12;
    camera.distortion.k2 = 0.04;
    camera.distortion.p1 = 8e-4;
    camera.distortion.p2 = -6e-4;
  }
  camera.cam_from_world = core::Rigid3::Identity();
  return camera;
}

// The board's sheet centred at (offset_x_m, offset_y_m) off the camera's
// axis at `distance_m`, printed side towards the camera and upright in the
// image, then turned by `tilt_rad` about the board's y axis and `roll_rad`
// about its normal. The camera's frame is the world's.
core::Rigid3 BoardFacingCamera(const core::CalibrationBoard& board, double distance_m, double tilt_rad,
                               double roll_rad, double offset_x_m = 0.0, double offset_y_m = 0.0) {
  Eigen::Matrix3d cam_from_board_upright;
  cam_from_board_upright << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  const Eigen::Matrix3d rotation = cam_from_board_upright *
                                   Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                   Eigen::AngleAxisd(tilt_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector2d centre = 0.5 * (board.SheetMin_m() + board.SheetMax_m());
  core::Rigid3 cam_from_board;
  cam_from_board.rotation = Eigen::Quaterniond(rotation);
  cam_from_board.translation =
      Eigen::Vector3d(offset_x_m, offset_y_m, distance_m) - rotation * Eigen::Vector3d(centre.x(), centre.y(), 0.0);
  return cam_from_board;
}

core::CalibrationBoard SmallAprilGrid() {
  core::CalibrationBoard board;
  board.kind = core::BoardKind::kAprilGrid;
  board.rows = 4;
  board.cols = 5;
  board.tag_size_m = 0.04;
  board.tag_spacing = 0.3;
  board.first_tag_id = 3;
  return board;
}

core::CalibrationBoard SmallChessboard(int rows = 7, int cols = 10) {
  core::CalibrationBoard board;
  board.kind = core::BoardKind::kChessboard;
  board.rows = rows;
  board.cols = cols;
  board.tag_size_m = 0.025;
  return board;
}

struct Scene {
  core::Camera camera;
  core::CalibrationBoard board;
  core::Rigid3 world_from_board;
};

core::Image Render(const Scene& scene, bool noise, std::uint64_t seed,
                   core::PixelFormat format = core::PixelFormat::kMono8) {
  synthetic::BoardImagingOptions options;
  options.noise = noise;
  options.format = format;
  synthetic::SeededRandom random(seed);
  core::Image image;
  synthetic::RenderBoardImage(scene.camera, scene.board, scene.world_from_board, options, random, image);
  return image;
}

// Errors of detected corners against the renderer's truth, summed over
// views.
struct Errors {
  int visible = 0;        // corners the truth calls visible
  int found = 0;          // visible corners found
  int wrong_index = 0;    // found at more than 1.5 px from their index's truth, or twice
  double sum_squares = 0.0;
  double max_px = 0.0;
  int count = 0;
  double Rms() const { return count > 0 ? std::sqrt(sum_squares / count) : 0.0; }
};

void Accumulate(const std::vector<DetectedCorner>& detected, const std::vector<synthetic::ProjectedCorner>& truth,
                Errors& errors) {
  std::set<int> seen;
  for (const synthetic::ProjectedCorner& corner : truth) errors.visible += corner.visible ? 1 : 0;
  for (const DetectedCorner& corner : detected) {
    if (corner.index < 0 || corner.index >= static_cast<int>(truth.size()) || !seen.insert(corner.index).second) {
      ++errors.wrong_index;
      continue;
    }
    const synthetic::ProjectedCorner& expected = truth[static_cast<std::size_t>(corner.index)];
    const double error = std::isnan(expected.uv_px.x()) ? 1e9 : (corner.position_px - expected.uv_px).norm();
    if (error > 1.5) {
      ++errors.wrong_index;
      continue;
    }
    // Found, though within kCornerImageMargin_px of the image's border:
    // right, but not counted.
    if (!expected.visible) continue;
    ++errors.found;
    errors.sum_squares += error * error;
    errors.max_px = std::max(errors.max_px, error);
    ++errors.count;
  }
}

void Report(const std::string& name, const Errors& errors) {
  std::printf("[ accuracy ] %s: %d/%d visible corners found, %d wrong, error RMS %.4f px, max %.4f px\n", name.c_str(),
              errors.found, errors.visible, errors.wrong_index, errors.Rms(), errors.max_px);
}

// Views of the small boards as a hand holds them: near and far, tilted and
// rolled, with and without lens distortion.
std::vector<Scene> AccuracyScenes(const core::CalibrationBoard& board) {
  std::vector<Scene> scenes;
  int k = 0;
  for (const bool distortion : {false, true}) {
    for (const double distance_m : {0.45, 0.7}) {
      for (const double tilt_deg : {0.0, 25.0, 45.0}) {
        const double roll_rad = 0.15 + 0.35 * k;
        scenes.push_back({SmallCamera(distortion), board,
                          BoardFacingCamera(board, distance_m, tilt_deg * kPi / 180.0, roll_rad,
                                            0.02 * ((k % 3) - 1), 0.015 * ((k % 2) * 2 - 1))});
        ++k;
      }
    }
  }
  return scenes;
}

Errors MeasureScenes(const std::vector<Scene>& scenes, const BoardDetectorOptions& options, bool noise) {
  Errors errors;
  std::uint64_t seed = 11;
  for (const Scene& scene : scenes) {
    const core::Image image = Render(scene, noise, seed++);
    Accumulate(DetectBoardCorners(image, scene.board, options),
               synthetic::ProjectBoardCorners(scene.camera, scene.board, scene.world_from_board), errors);
  }
  return errors;
}


// Measured on these 12 views (docs/detect.md): AprilGrid with the edge
// lines 0.019 px RMS, 0.080 px max without noise, 0.022 / 0.090 with it;
// libapriltag's own corners 0.077 / 0.26. Chessboard 0.034 / 0.091, with
// noise 0.036 / 0.109.
TEST(BoardDetectorTest, AprilGridCornersAreFoundAccurately) {
  const std::vector<Scene> scenes = AccuracyScenes(SmallAprilGrid());
  for (const bool noise : {false, true}) {
    BoardDetectorOptions unrefined;
    unrefined.refine_tag_edges = false;
    const Errors refined_errors = MeasureScenes(scenes, BoardDetectorOptions{}, noise);
    const Errors unrefined_errors = MeasureScenes(scenes, unrefined, noise);
    Report(std::string("AprilGrid, edge lines") + (noise ? ", noise" : ""), refined_errors);
    Report(std::string("AprilGrid, libapriltag's corners") + (noise ? ", noise" : ""), unrefined_errors);
    for (const Errors& errors : {refined_errors, unrefined_errors}) {
      EXPECT_EQ(errors.found, errors.visible);
      EXPECT_EQ(errors.wrong_index, 0);
    }
    EXPECT_LT(refined_errors.Rms(), 0.03);
    EXPECT_LT(refined_errors.max_px, 0.12);
    // The refinement is what makes them so: at least twice as close.
    EXPECT_LT(2.0 * refined_errors.Rms(), unrefined_errors.Rms());
  }
}

// Other families, a reversed border (tagStandard41h12: the quad's inside is
// white, its outside black) among them.
TEST(BoardDetectorTest, OtherTagFamiliesAreFoundAccurately) {
  for (const char* family : {"tag25h9", "tagStandard41h12", "tagCircle21h7"}) {
    core::CalibrationBoard board = SmallAprilGrid();
    board.tag_family = family;
    board.tag_spacing = 1.0;
    board.tag_size_m = 0.03;
    board.first_tag_id = 0;
    const std::vector<Scene> scenes = {
        {SmallCamera(true), board, BoardFacingCamera(board, 0.5, 0.4, 0.3)},
        {SmallCamera(false), board, BoardFacingCamera(board, 0.45, 0.0, -0.2)}};
    BoardDetectorOptions unrefined;
    unrefined.refine_tag_edges = false;
    const Errors errors = MeasureScenes(scenes, BoardDetectorOptions{}, true);
    const Errors unrefined_errors = MeasureScenes(scenes, unrefined, true);
    Report(std::string(family) + ", edge lines", errors);
    Report(std::string(family) + ", libapriltag's corners", unrefined_errors);
    EXPECT_EQ(errors.found, errors.visible);
    EXPECT_EQ(errors.wrong_index, 0);
    EXPECT_LT(errors.Rms(), 0.03);
    EXPECT_LT(errors.Rms(), unrefined_errors.Rms());
  }
}

TEST(BoardDetectorTest, ChessboardCornersAreFoundAccurately) {
  const std::vector<Scene> scenes = AccuracyScenes(SmallChessboard());
  for (const bool noise : {false, true}) {
    const Errors errors = MeasureScenes(scenes, BoardDetectorOptions{}, noise);
    Report(std::string("chessboard") + (noise ? ", noise" : ""), errors);
    EXPECT_EQ(errors.found, errors.visible);
    EXPECT_EQ(errors.wrong_index, 0);
    EXPECT_LT(errors.Rms(), 0.045);
    EXPECT_LT(errors.max_px, 0.14);
  }
}

TEST(BoardDetectorTest, PartlyVisibleAprilGridGivesTheTagsItShows) {
  const core::CalibrationBoard board = SmallAprilGrid();
  for (const double shift_m : {-0.2, 0.19}) {
    // Shifted sideways at 0.45 m: about half the board leaves the image.
    const Scene scene{SmallCamera(true), board, BoardFacingCamera(board, 0.45, 0.3, 0.2, shift_m, 0.05)};
    const std::vector<synthetic::ProjectedCorner> truth =
        synthetic::ProjectBoardCorners(scene.camera, scene.board, scene.world_from_board);
    const std::vector<DetectedCorner> detected = DetectBoardCorners(Render(scene, true, 5), board);
    Errors errors;
    Accumulate(detected, truth, errors);
    // Every tag whose four corners are in the image is found.
    std::set<int> found;
    for (const DetectedCorner& corner : detected) found.insert(corner.index);
    int whole_tags = 0;
    for (int tag = 0; tag < board.rows * board.cols; ++tag) {
      bool whole = true;
      for (int k = 0; k < 4; ++k) whole = whole && truth[static_cast<std::size_t>(4 * tag + k)].visible;
      if (!whole) continue;
      ++whole_tags;
      for (int k = 0; k < 4; ++k) EXPECT_TRUE(found.contains(4 * tag + k)) << "tag " << tag << " corner " << k;
    }
    std::printf("[ partial  ] shift %.2f m: %d of %d tags in the image, %zu corners found\n", shift_m, whole_tags,
                board.rows * board.cols, detected.size());
    EXPECT_GT(whole_tags, 4);
    EXPECT_LT(whole_tags, board.rows * board.cols - 4);
    EXPECT_EQ(errors.wrong_index, 0);
    EXPECT_LT(errors.max_px, 0.15);
  }
}

// Rolled all the way round and tilted: OpenCV starts its grid from
// whichever end it likes; the squares' colours decide the indices.
TEST(BoardDetectorTest, TurnedChessboardGetsItsOwnIndices) {
  for (const auto& [rows, cols] : {std::pair{7, 10}, std::pair{6, 9}, std::pair{8, 5}}) {
    const core::CalibrationBoard board = SmallChessboard(rows, cols);
    for (const double roll_deg : {0.0, 75.0, 180.0, 200.0, 265.0, -30.0}) {
      for (const double tilt_deg : {0.0, 40.0}) {
        SCOPED_TRACE(std::to_string(rows) + " x " + std::to_string(cols) + " roll " + std::to_string(roll_deg) +
                     " tilt " + std::to_string(tilt_deg));
        const Scene scene{SmallCamera(true), board,
                          BoardFacingCamera(board, 0.45, tilt_deg * kPi / 180.0, roll_deg * kPi / 180.0)};
        Errors errors;
        const std::vector<DetectedCorner> detected = DetectBoardCorners(Render(scene, true, 7), board);
        Accumulate(detected, synthetic::ProjectBoardCorners(scene.camera, scene.board, scene.world_from_board),
                   errors);
        EXPECT_EQ(errors.found, errors.visible);
        EXPECT_EQ(errors.wrong_index, 0);
      }
    }
  }
}

// rows + cols even: turned by 180° the board looks the same. The numbering
// with +y up in the image is taken, as the header says: right below 90°
// from upright, the 180° turn of the truth beyond. A square board of 5 x 5
// looks the same turned by 90° too: then +y is within 45° of the image's up.
TEST(BoardDetectorTest, SymmetricChessboardIsNumberedUpright) {
  const core::CalibrationBoard board = SmallChessboard(7, 9);
  const int count = board.CornerCount();
  for (const double roll_deg : {20.0, -70.0, 120.0, 180.0, 250.0}) {
    SCOPED_TRACE(roll_deg);
    const Scene scene{SmallCamera(false), board, BoardFacingCamera(board, 0.45, 0.4, roll_deg * kPi / 180.0)};
    const std::vector<synthetic::ProjectedCorner> truth =
        synthetic::ProjectBoardCorners(scene.camera, scene.board, scene.world_from_board);
    const std::vector<DetectedCorner> detected = DetectBoardCorners(Render(scene, true, 8), board);
    ASSERT_EQ(static_cast<int>(detected.size()), count);
    const double roll = std::remainder(roll_deg, 360.0);
    const bool upright = std::abs(roll) < 90.0;
    for (const DetectedCorner& corner : detected) {
      const int expected = upright ? corner.index : count - 1 - corner.index;
      EXPECT_LT((corner.position_px - truth[static_cast<std::size_t>(expected)].uv_px).norm(), 0.3) << corner.index;
    }
  }
  const core::CalibrationBoard square = SmallChessboard(5, 5);
  for (const double roll_deg : {30.0, 75.0, 160.0, 250.0, -100.0}) {
    SCOPED_TRACE(roll_deg);
    const Scene scene{SmallCamera(false), square, BoardFacingCamera(square, 0.45, 0.3, roll_deg * kPi / 180.0)};
    const std::vector<synthetic::ProjectedCorner> truth =
        synthetic::ProjectBoardCorners(scene.camera, scene.board, scene.world_from_board);
    const std::vector<DetectedCorner> detected = DetectBoardCorners(Render(scene, true, 8), square);
    ASSERT_EQ(detected.size(), truth.size());
    // Each corner where a true corner is, and +y (corner 0 to corner 12,
    // the first column's top) within 45° of the image's up.
    for (const DetectedCorner& corner : detected) {
      double nearest = 1e9;
      for (const synthetic::ProjectedCorner& point : truth) {
        nearest = std::min(nearest, (corner.position_px - point.uv_px).norm());
      }
      EXPECT_LT(nearest, 0.3);
    }
    const Eigen::Vector2d up = (detected[12].position_px - detected[0].position_px).normalized();
    EXPECT_GT(-up.y(), std::cos(46.0 * kPi / 180.0));
  }
}

TEST(BoardDetectorTest, NoBoardGivesNoCorners) {
  for (const core::CalibrationBoard& board : {SmallAprilGrid(), SmallChessboard()}) {
    // Seen from behind (its plain back), and beside the camera.
    const core::Rigid3 facing = BoardFacingCamera(board, 0.5, 0.0, 0.1);
    const core::Rigid3 behind =
        facing * core::Rigid3{Eigen::Quaterniond(Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitY())),
                              Eigen::Vector3d(0.3, 0.0, 0.0)};
    const core::Rigid3 beside = BoardFacingCamera(board, 0.5, 0.0, 0.1, 2.0, 0.0);
    for (const core::Rigid3& world_from_board : {behind, beside}) {
      const Scene scene{SmallCamera(false), board, world_from_board};
      const core::Image image = Render(scene, true, 9);
      EXPECT_TRUE(DetectBoardCorners(image, board).empty());
    }
    // Noise alone.
    core::Image noise({200, 160}, core::PixelFormat::kMono8);
    std::uint32_t state = 12345;
    for (std::uint8_t& pixel : noise.Bytes()) {
      state = state * 1664525u + 1013904223u;
      pixel = static_cast<std::uint8_t>(state >> 24);
    }
    EXPECT_TRUE(DetectBoardCorners(noise, board).empty());
  }
}

TEST(BoardDetectorTest, Mono16ImagesAreDetectedAsWell) {
  for (const core::CalibrationBoard& board : {SmallAprilGrid(), SmallChessboard()}) {
    const Scene scene{SmallCamera(true), board, BoardFacingCamera(board, 0.5, 0.5, 0.3)};
    core::Image image = Render(scene, true, 10, core::PixelFormat::kMono16);
    ASSERT_EQ(image.Format(), core::PixelFormat::kMono16);
    const std::vector<synthetic::ProjectedCorner> truth =
        synthetic::ProjectBoardCorners(scene.camera, scene.board, scene.world_from_board);
    for (const int shift : {0, 4}) {
      // shift 4: a 12-bit camera's counts in a 16-bit image.
      if (shift > 0) {
        for (int y = 0; y < image.Height(); ++y) {
          for (std::uint16_t& value : image.Row16(y)) value = static_cast<std::uint16_t>(value >> shift);
        }
      }
      Errors errors;
      Accumulate(DetectBoardCorners(image, board), truth, errors);
      EXPECT_EQ(errors.found, errors.visible) << shift;
      EXPECT_EQ(errors.wrong_index, 0) << shift;
      EXPECT_LT(errors.Rms(), 0.06) << shift;
    }
  }
}

TEST(BoardDetectorTest, BadOptionsBoardsAndImagesAreErrors) {
  const core::CalibrationBoard board = SmallAprilGrid();
  const core::Image image({64, 48}, core::PixelFormat::kMono8);
  EXPECT_NO_THROW(BoardDetectorOptions{}.Check());
  const auto expect_error = [&](const BoardDetectorOptions& options, const std::string& name) {
    try {
      DetectBoardCorners(image, board, options);
      ADD_FAILURE() << name << " accepted";
    } catch (const core::Error& error) {
      EXPECT_NE(std::string(error.what()).find(name), std::string::npos) << error.what();
    }
  };
  BoardDetectorOptions options;
  options.chessboard_half_window_px = -1;
  expect_error(options, "chessboard_half_window_px");
  options = {};
  options.refine_half_window_px = 31;
  expect_error(options, "refine_half_window_px");
  options = {};
  options.apriltag_decimate = 0.5;
  expect_error(options, "apriltag_decimate");
  options.apriltag_decimate = std::nan("");
  expect_error(options, "apriltag_decimate");
  core::CalibrationBoard bad = board;
  bad.tag_family = "tag99h99";
  EXPECT_THROW(DetectBoardCorners(image, bad), core::Error);
  bad = SmallChessboard();
  bad.rows = 1;
  EXPECT_THROW(DetectBoardCorners(image, bad), core::Error);
  bad.rows = 3;  // a valid board, too small for OpenCV's detector
  EXPECT_NO_THROW(bad.Check());
  EXPECT_THROW(DetectBoardCorners(image, bad), core::Error);
  EXPECT_THROW(DetectBoardCorners(core::Image(), board), core::Error);
}

// ---- real photographs --------------------------------------------------------

std::filesystem::path CalibrationData(const std::string& folder) {
  return std::filesystem::path(OPTICAP_SHARED_DATA_DIR) / "calib" / folder;
}

// Our corners of one view against OpenCV 4.6's reference corners (its own
// order): each of ours matched to the nearest reference corner; the matching
// must be one to one and a symmetry of the grid (OpenCV's order a turn or
// flip of the board's indices).
struct ViewComparison {
  bool found = false;
  bool one_to_one = false;
  bool grid_symmetry = false;
  std::vector<double> differences_px;
  double max_px = 0.0;
};

ViewComparison CompareWithReference(const std::vector<DetectedCorner>& detected, const nlohmann::json& reference,
                                    int inner_cols, int inner_rows) {
  ViewComparison comparison;
  comparison.found = static_cast<int>(detected.size()) == inner_cols * inner_rows;
  if (!comparison.found) return comparison;
  std::vector<int> match(detected.size());
  std::set<int> used;
  for (std::size_t k = 0; k < detected.size(); ++k) {
    double best = 1e18;
    for (std::size_t r = 0; r < reference.size(); ++r) {
      const Eigen::Vector2d point(reference[r][0].get<double>(), reference[r][1].get<double>());
      const double distance = (detected[k].position_px - point).norm();
      if (distance < best) {
        best = distance;
        match[k] = static_cast<int>(r);
      }
    }
    used.insert(match[k]);
    comparison.differences_px.push_back(best);
    comparison.max_px = std::max(comparison.max_px, best);
  }
  comparison.one_to_one = used.size() == detected.size();
  // OpenCV's rows have inner_cols points (pattern size (cols-1, rows-1)).
  comparison.grid_symmetry = false;
  for (const bool flip_i : {false, true}) {
    for (const bool flip_j : {false, true}) {
      bool all = true;
      for (std::size_t k = 0; k < detected.size(); ++k) {
        const int i = detected[k].index % inner_cols;
        const int j = detected[k].index / inner_cols;
        const int a = flip_i ? inner_cols - 1 - i : i;
        const int b = flip_j ? inner_rows - 1 - j : j;
        all = all && match[k] == b * inner_cols + a;
      }
      comparison.grid_symmetry = comparison.grid_symmetry || all;
    }
  }
  return comparison;
}

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values.empty() ? 0.0 : values[values.size() / 2];
}

// The OpenCV stereo sample, 13 views per camera of a 9 x 6 chessboard
// (board: 7 x 10 squares of 25 mm). The reference is
// findChessboardCorners + cornerSubPix with an 11 px half-window, which
// DetectBoardCorners caps at 0.45 of the smallest square: on the views whose
// smallest squares (21-24 px) bring it down to 9-10 px (left02, right02,
// right07) a few corners differ by pixels, and how straight each board row
// and column is once undistorted with the reference calibration is printed
// for both.
TEST(BoardDetectorTest, OpenCvStereoSampleMatchesOpenCv) {
  const std::filesystem::path folder = CalibrationData("opencv-stereo-9x6");
  if (!std::filesystem::is_directory(folder)) GTEST_SKIP() << "real test data missing: " << folder;
  std::ifstream stream(folder / "reference_opencv46.json");
  const nlohmann::json reference = nlohmann::json::parse(stream);
  const core::CalibrationBoard board = SmallChessboard(7, 10);
  std::vector<double> all;
  int views = 0, close_views = 0;
  for (const std::string side : {"left", "right"}) {
    const nlohmann::json& calibration = reference[side + "_default"];
    cv::Mat camera_matrix(3, 3, CV_64F), distortion(1, 5, CV_64F);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) camera_matrix.at<double>(r, c) = calibration["K"][r][c].get<double>();
    }
    for (int k = 0; k < 5; ++k) distortion.at<double>(0, k) = calibration["dist"][k].get<double>();
    for (const auto& [view, corners] : reference["corners_px"][side].items()) {
      SCOPED_TRACE(side + view);
      const core::Image image = io::ReadGreyImageFile(folder / (side + view + ".jpg"));
      const std::vector<DetectedCorner> detected = DetectBoardCorners(image, board);
      const ViewComparison comparison = CompareWithReference(detected, corners, 9, 6);
      ASSERT_TRUE(comparison.found);
      EXPECT_TRUE(comparison.one_to_one);
      EXPECT_TRUE(comparison.grid_symmetry);
      ++views;
      all.insert(all.end(), comparison.differences_px.begin(), comparison.differences_px.end());
      if (comparison.max_px < 0.05) {
        ++close_views;
        continue;
      }
      // Straightness: RMS distance of the undistorted corners from the
      // line fitted to each row and column of the board.
      const auto straightness = [&](const std::vector<cv::Point2f>& points) {
        std::vector<cv::Point2f> undistorted;
        cv::undistortPoints(points, undistorted, camera_matrix, distortion, cv::noArray(), camera_matrix);
        double sum_squares = 0.0;
        int count = 0;
        for (const bool rows : {true, false}) {
          for (int line = 0; line < (rows ? 6 : 9); ++line) {
            std::vector<cv::Point2f> on_line;
            for (int k = 0; k < (rows ? 9 : 6); ++k) {
              on_line.push_back(undistorted[static_cast<std::size_t>(rows ? line * 9 + k : k * 9 + line)]);
            }
            cv::Vec4f fit;
            cv::fitLine(on_line, fit, cv::DIST_L2, 0, 1e-6, 1e-6);
            for (const cv::Point2f& p : on_line) {
              const double d = (p.x - fit[2]) * fit[1] - (p.y - fit[3]) * fit[0];
              sum_squares += d * d;
              ++count;
            }
          }
        }
        return std::sqrt(sum_squares / count);
      };
      // Both in the board's index order.
      std::vector<cv::Point2f> ours(54), theirs(54);
      for (const DetectedCorner& corner : detected) {
        ours[static_cast<std::size_t>(corner.index)] = cv::Point2f(static_cast<float>(corner.position_px.x()),
                                                                   static_cast<float>(corner.position_px.y()));
        double best = 1e18;
        for (const auto& point : corners) {
          const Eigen::Vector2d p(point[0].get<double>(), point[1].get<double>());
          if ((p - corner.position_px).norm() < best) {
            best = (p - corner.position_px).norm();
            theirs[static_cast<std::size_t>(corner.index)] =
                cv::Point2f(static_cast<float>(p.x()), static_cast<float>(p.y()));
          }
        }
      }
      const double ours_px = straightness(ours);
      const double theirs_px = straightness(theirs);
      std::printf("[ real     ] %s%s: up to %.3f px from OpenCV's; rows and columns straight to %.3f px RMS "
                  "(OpenCV's %.3f px)\n",
                  side.c_str(), view.c_str(), comparison.max_px, ours_px, theirs_px);
      // (The reference calibration was fitted to OpenCV's corners, so this
      // measure leans their way; ours must still be no worse than twice.)
      EXPECT_LT(ours_px, 2.0 * theirs_px);
    }
  }
  std::printf("[ real     ] OpenCV stereo sample: %d views, %d within 0.05 px of OpenCV's corners; "
              "median difference %.4f px\n",
              views, close_views, Median(all));
  EXPECT_EQ(views, 26);
  EXPECT_GE(close_views, 22);
  EXPECT_LT(Median(all), 0.01);
}

// Pose2Sim's demo: 4 cameras, a hand-held 4 x 7 chessboard (board: 8 x 5
// squares of 60 mm), 1088 x 1920 colour JPEGs.
TEST(BoardDetectorTest, Pose2SimDemoMatchesOpenCv) {
  const std::filesystem::path folder = CalibrationData("pose2sim-demo-chess-4x7");
  if (!std::filesystem::is_directory(folder)) GTEST_SKIP() << "real test data missing: " << folder;
  std::ifstream stream(folder / "reference_opencv46.json");
  const nlohmann::json reference = nlohmann::json::parse(stream);
  const core::CalibrationBoard board = SmallChessboard(8, 5);
  std::vector<double> all;
  double max_px = 0.0;
  int views = 0;
  for (const auto& [camera, data] : reference["cameras"].items()) {
    for (const auto& [file, corners] : data["corners_px"].items()) {
      SCOPED_TRACE(file);
      const core::Image image = io::ReadGreyImageFile(folder / camera / file);
      ASSERT_EQ(image.Width(), data["image_size"][0].get<int>());
      const ViewComparison comparison = CompareWithReference(DetectBoardCorners(image, board), corners, 4, 7);
      ASSERT_TRUE(comparison.found);
      EXPECT_TRUE(comparison.one_to_one);
      EXPECT_TRUE(comparison.grid_symmetry);
      ++views;
      all.insert(all.end(), comparison.differences_px.begin(), comparison.differences_px.end());
      max_px = std::max(max_px, comparison.max_px);
    }
  }
  std::printf("[ real     ] Pose2Sim demo: %d views, difference from OpenCV's corners median %.4f px, max %.4f px\n",
              views, Median(all), max_px);
  EXPECT_EQ(views, 25);
  EXPECT_LT(Median(all), 0.02);
  EXPECT_LT(max_px, 0.2);
}

// Kalibr's print, described as opticap's: libapriltag decodes none of its
// tags, and the grid is looked for as Kalibr prints it.
TEST(BoardDetectorTest, KalibrPrintIsFoundThroughTheFallback) {
  const std::filesystem::path folder = CalibrationData("kalibr-aprilgrid-6x6-photos");
  if (!std::filesystem::is_directory(folder)) GTEST_SKIP() << "real test data missing: " << folder;
  core::CalibrationBoard board;
  board.rows = 6;
  board.cols = 6;
  board.tag_size_m = 0.088;
  board.tag_spacing = 0.3;
  const std::vector<DetectedCorner> corners =
      DetectBoardCorners(io::ReadGreyImageFile(folder / "001_half.jpg"), board);
  std::printf("[ real     ] Kalibr grid 001_half.jpg as an opticap board: %zu corners\n", corners.size());
  EXPECT_GE(corners.size(), 30u * 4u);
}

}  // namespace
}  // namespace opticap::detect
