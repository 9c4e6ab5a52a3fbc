#include "aruco_board_detector.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "opticap/synthetic/board_rendering.h"
#include "opticap/synthetic/seeded_random.h"

namespace opticap::detect::internal {
namespace {

constexpr double kPi = 3.14159265358979323846;

core::Camera TestCamera() {
  core::Camera camera;
  camera.name = "test";
  camera.image_size = {1280, 1024};
  camera.intrinsics = {900.0, 902.0, 641.3, 509.7, 0.0};
  camera.distortion.k1 = -0.12;
  camera.distortion.k2 = 0.04;
  camera.distortion.p1 = 8e-4;
  camera.distortion.p2 = -6e-4;
  camera.cam_from_world = core::Rigid3::Identity();
  return camera;
}

// The sheet centred on the optical axis at `distance_m`, upright, turned by
// `tilt_rad` about the board's y axis and `roll_rad` about its normal, then
// moved by `shift_m` along the camera's x (to cut it by the image border).
core::Rigid3 BoardFacingCamera(const core::CalibrationBoard& board, double distance_m, double tilt_rad,
                               double roll_rad, double shift_m = 0.0) {
  Eigen::Matrix3d cam_from_board_upright;
  cam_from_board_upright << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  const Eigen::Matrix3d rotation = cam_from_board_upright *
                                   Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                   Eigen::AngleAxisd(tilt_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector2d centre = 0.5 * (board.SheetMin_m() + board.SheetMax_m());
  core::Rigid3 cam_from_board;
  cam_from_board.rotation = Eigen::Quaterniond(rotation);
  cam_from_board.translation =
      Eigen::Vector3d(shift_m, 0.0, distance_m) - rotation * Eigen::Vector3d(centre.x(), centre.y(), 0.0);
  return cam_from_board;
}

cv::Mat Render(const core::Camera& camera, const core::CalibrationBoard& board, const core::Rigid3& world_from_board,
               std::uint64_t seed) {
  synthetic::SeededRandom random(seed);
  core::Image image;
  synthetic::RenderBoardImage(camera, board, world_from_board, synthetic::BoardImagingOptions{}, random, image);
  return cv::Mat(image.Height(), image.Width(), CV_8UC1, image.Bytes().data()).clone();
}

struct Errors {
  int visible = 0;      // corners the truth calls visible
  int found = 0;
  int not_visible = 0;  // found where the truth says the corner is not visible
  int out_of_order = 0;
  double max_px = 0.0;
  double rms_px = 0.0;
  Eigen::Vector2d mean_px = Eigen::Vector2d::Zero();
};

Errors Compare(const std::vector<DetectedCorner>& detected, const std::vector<synthetic::ProjectedCorner>& truth) {
  Errors errors;
  for (const synthetic::ProjectedCorner& corner : truth) errors.visible += corner.visible ? 1 : 0;
  double sum_squares = 0.0;
  int previous = -1;
  for (const DetectedCorner& corner : detected) {
    if (corner.index <= previous) ++errors.out_of_order;
    previous = corner.index;
    const synthetic::ProjectedCorner& expected = truth.at(static_cast<std::size_t>(corner.index));
    if (!expected.visible) {
      ++errors.not_visible;
      continue;
    }
    ++errors.found;
    const Eigen::Vector2d error = corner.position_px - expected.uv_px;
    errors.max_px = std::max(errors.max_px, error.norm());
    errors.mean_px += error;
    sum_squares += error.squaredNorm();
  }
  if (errors.found > 0) {
    errors.rms_px = std::sqrt(sum_squares / errors.found);
    errors.mean_px /= errors.found;
  }
  return errors;
}

void Report(const std::string& name, const Errors& e) {
  std::printf("[ accuracy ] %s: %d/%d corners, error max %.3f px, RMS %.3f px, mean (%+.3f, %+.3f) px\n",
              name.c_str(), e.found, e.visible, e.max_px, e.rms_px, e.mean_px.x(), e.mean_px.y());
}

// OpenCV 4.6 alone, as its documentation uses it: detectMarkers and
// interpolateCornersCharuco, corner ids taken as indices.
std::vector<DetectedCorner> PlainOpenCvCharuco(const cv::Mat& grey, const core::CalibrationBoard& board) {
  const cv::Ptr<cv::aruco::Dictionary> dictionary =
      cv::aruco::getPredefinedDictionary(static_cast<int>(board.aruco_dictionary));
  std::vector<std::vector<cv::Point2f>> marker_corners;
  std::vector<int> marker_ids;
  cv::aruco::detectMarkers(grey, dictionary, marker_corners, marker_ids);
  const cv::Ptr<cv::aruco::CharucoBoard> opencv = cv::aruco::CharucoBoard::create(
      board.cols, board.rows, static_cast<float>(board.tag_size_m), static_cast<float>(board.marker_size_m), dictionary);
  for (int& id : opencv->ids) id += board.first_tag_id;
  std::vector<cv::Point2f> corners;
  std::vector<int> ids;
  if (!marker_ids.empty()) cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, grey, opencv, corners, ids);
  std::map<int, Eigen::Vector2d> by_index;
  for (std::size_t i = 0; i < ids.size(); ++i) by_index[ids[i]] = Eigen::Vector2d(corners[i].x, corners[i].y);
  std::vector<DetectedCorner> detected;
  for (const auto& [index, p] : by_index) detected.push_back({index, p});
  return detected;
}

core::CalibrationBoard CharucoBoard(int rows, int cols, core::ArucoDictionary dictionary, int first_id) {
  core::CalibrationBoard board;
  board.kind = core::BoardKind::kCharuco;
  board.rows = rows;
  board.cols = cols;
  board.tag_size_m = 0.05;
  board.marker_size_m = 0.036;
  board.aruco_dictionary = dictionary;
  board.first_tag_id = first_id;
  return board;
}

// Measured on these views (docs/detect.md): plain OpenCV's corners are off
// by (+0.5, +0.5) px, 0.7 px RMS; ours 0.034..0.061 px RMS, 0.092 px at
// most (the frontal view, whose edges share one sub-pixel phase, is the
// worst).
constexpr double kCharucoMaxError_px = 0.12;
constexpr double kCharucoRmsError_px = 0.07;
constexpr double kCharucoMeanError_px = 0.03;

TEST(ArucoBoardDetectorTest, CharucoCornersOnRenderedBoards) {
  struct Case {
    std::string name;
    core::CalibrationBoard board;
    double tilt_deg, roll_rad, shift_m;
    bool partial;
  };
  std::vector<Case> cases = {
      {"6x9 (even rows) DICT_5X5_100, frontal", CharucoBoard(6, 9, core::ArucoDictionary::k5x5_100, 0), 0.0, 0.1, 0.0,
       false},
      {"7x10 (odd rows) DICT_6X6_250, tilted 40 deg", CharucoBoard(7, 10, core::ArucoDictionary::k6x6_250, 30), 40.0,
       -0.3, 0.0, false},
      {"8x11 DICT_APRILTAG_36h11, tilted 30 deg", CharucoBoard(8, 11, core::ArucoDictionary::kAprilTag36h11, 100),
       30.0, 0.5, 0.0, false},
      {"6x9 DICT_4X4_100, partial", CharucoBoard(6, 9, core::ArucoDictionary::k4x4_100, 0), 20.0, 0.2, 0.55, true},
  };
  Case legacy{"6x9 legacy layout, tilted 25 deg", CharucoBoard(6, 9, core::ArucoDictionary::k5x5_100, 5), 25.0, 0.2,
              0.0, false};
  legacy.board.legacy_layout = true;
  cases.push_back(legacy);
  const core::Camera camera = TestCamera();
  for (const Case& c : cases) {
    const core::Rigid3 world_from_board = BoardFacingCamera(c.board, 0.85, c.tilt_deg * kPi / 180.0, c.roll_rad, c.shift_m);
    const cv::Mat grey = Render(camera, c.board, world_from_board, 7);
    const std::vector<synthetic::ProjectedCorner> truth = synthetic::ProjectBoardCorners(camera, c.board, world_from_board);
    const Errors ours = Compare(DetectCharucoCorners(grey, c.board, BoardDetectorOptions{}), truth);
    Report("ChArUco " + c.name, ours);
    BoardDetectorOptions unrefined;
    unrefined.refine_half_window_px = 0;
    const Errors bias_only = Compare(DetectCharucoCorners(grey, c.board, unrefined), truth);
    Report("ChArUco " + c.name + ", OpenCV's corners less the bias", bias_only);
    if (!c.board.legacy_layout) {
      const Errors plain = Compare(PlainOpenCvCharuco(grey, c.board), truth);
      Report("ChArUco " + c.name + ", plain OpenCV", plain);
      EXPECT_NEAR(plain.mean_px.x(), 0.5, 0.1) << c.name;
      EXPECT_NEAR(plain.mean_px.y(), 0.5, 0.1) << c.name;
    }
    EXPECT_EQ(ours.out_of_order, 0) << c.name;
    EXPECT_EQ(ours.not_visible, 0) << c.name;
    if (c.partial) {
      EXPECT_LT(ours.visible, c.board.CornerCount()) << c.name << ": the view should cut the board";
      // Corners whose markers the border cuts cannot be interpolated.
      EXPECT_GE(ours.found, ours.visible * 3 / 4) << c.name;
    } else {
      EXPECT_EQ(ours.visible, c.board.CornerCount()) << c.name;
      EXPECT_EQ(ours.found, ours.visible) << c.name;
    }
    EXPECT_LT(ours.max_px, kCharucoMaxError_px) << c.name;
    EXPECT_LT(ours.rms_px, kCharucoRmsError_px) << c.name;
    EXPECT_LT(ours.mean_px.norm(), kCharucoMeanError_px) << c.name;
    EXPECT_LT(bias_only.mean_px.norm(), 0.1) << c.name;
  }
}

TEST(ArucoBoardDetectorTest, CharucoBoardOfAnotherLayoutGivesNoWrongCorners) {
  // An even-row board printed in the legacy layout, read as the current
  // one: its markers sit in other squares, so OpenCV interpolates nothing
  // consistent; whatever it reports must not pass for the truth.
  core::CalibrationBoard printed = CharucoBoard(6, 9, core::ArucoDictionary::k5x5_100, 0);
  printed.legacy_layout = true;
  core::CalibrationBoard assumed = printed;
  assumed.legacy_layout = false;
  const core::Camera camera = TestCamera();
  const core::Rigid3 world_from_board = BoardFacingCamera(printed, 0.85, 0.3, 0.1);
  const cv::Mat grey = Render(camera, printed, world_from_board, 3);
  const std::vector<synthetic::ProjectedCorner> truth = synthetic::ProjectBoardCorners(camera, printed, world_from_board);
  const std::vector<DetectedCorner> right = DetectCharucoCorners(grey, printed, BoardDetectorOptions{});
  const std::vector<DetectedCorner> wrong = DetectCharucoCorners(grey, assumed, BoardDetectorOptions{});
  EXPECT_EQ(static_cast<int>(right.size()), printed.CornerCount());
  int near_truth = 0;
  for (const DetectedCorner& corner : wrong) {
    near_truth += (corner.position_px - truth[static_cast<std::size_t>(corner.index)].uv_px).norm() < 1.0 ? 1 : 0;
  }
  std::printf("[ layout ] legacy print read as current: %zu corners, %d of them at their true pixel\n", wrong.size(),
              near_truth);
  EXPECT_LT(near_truth, printed.CornerCount() / 4);
}

TEST(ArucoBoardDetectorTest, KalibrAprilGridOnRenderedBoards) {
  core::CalibrationBoard board;
  board.rows = 5;
  board.cols = 6;
  board.tag_size_m = 0.06;
  board.tag_spacing = 0.3;
  board.first_tag_id = 4;
  board.corner_squares = true;
  const core::Camera camera = TestCamera();
  struct View {
    const char* name;
    double tilt_deg, roll_rad, shift_m;
  };
  for (const View& view : {View{"frontal", 0.0, 0.1, 0.0}, View{"tilted 40 deg", 40.0, -0.4, 0.0},
                           View{"partial", 20.0, 0.3, 0.5}}) {
    const core::Rigid3 world_from_board = BoardFacingCamera(board, 0.9, view.tilt_deg * kPi / 180.0, view.roll_rad, view.shift_m);
    const cv::Mat grey = Render(camera, board, world_from_board, 5);
    const std::vector<synthetic::ProjectedCorner> truth = synthetic::ProjectBoardCorners(camera, board, world_from_board);
    const Errors ours = Compare(DetectKalibrAprilGridCorners(grey, board, BoardDetectorOptions{}), truth);
    BoardDetectorOptions unrefined;
    unrefined.refine_half_window_px = 0;
    const Errors raw = Compare(DetectKalibrAprilGridCorners(grey, board, unrefined), truth);
    Report(std::string("Kalibr AprilGrid ") + view.name, ours);
    Report(std::string("Kalibr AprilGrid ") + view.name + ", OpenCV's unrefined corners", raw);
    EXPECT_EQ(ours.out_of_order, 0);
    EXPECT_EQ(ours.not_visible, 0) << view.name;
    if (view.shift_m == 0.0) {
      EXPECT_EQ(ours.found, board.CornerCount()) << view.name;
    } else {
      EXPECT_LT(ours.visible, board.CornerCount()) << view.name;
      EXPECT_GE(ours.found, ours.visible * 3 / 4) << view.name;
    }
    // Measured: 0.034..0.062 px RMS, 0.111 px at most (frontal).
    EXPECT_LT(ours.max_px, 0.13) << view.name;
    EXPECT_LT(ours.rms_px, 0.07) << view.name;
  }
}

TEST(ArucoBoardDetectorTest, DetectBoardCornersReadsCharucoInBothPixelFormats) {
  const core::CalibrationBoard board = CharucoBoard(5, 7, core::ArucoDictionary::k6x6_250, 0);
  const core::Camera camera = TestCamera();
  const core::Rigid3 world_from_board = BoardFacingCamera(board, 0.7, 0.4, 0.2);
  const std::vector<synthetic::ProjectedCorner> truth = synthetic::ProjectBoardCorners(camera, board, world_from_board);
  for (core::PixelFormat format : {core::PixelFormat::kMono8, core::PixelFormat::kMono16}) {
    synthetic::BoardImagingOptions imaging;
    imaging.format = format;
    synthetic::SeededRandom random(9);
    core::Image image;
    synthetic::RenderBoardImage(camera, board, world_from_board, imaging, random, image);
    const Errors errors = Compare(DetectBoardCorners(image, board), truth);
    EXPECT_EQ(errors.found, board.CornerCount());
    EXPECT_EQ(errors.out_of_order, 0);
    EXPECT_LT(errors.max_px, kCharucoMaxError_px);
  }
  // A board of another dictionary is not read.
  core::CalibrationBoard other = board;
  other.aruco_dictionary = core::ArucoDictionary::k4x4_50;
  synthetic::SeededRandom random(9);
  core::Image image;
  synthetic::RenderBoardImage(camera, board, world_from_board, synthetic::BoardImagingOptions{}, random, image);
  EXPECT_TRUE(DetectBoardCorners(image, other).empty());
}

// ---- real photographs of a Kalibr grid ------------------------------------

// Least-squares homography from the board plane to the image and its
// residuals.
struct HomographyFit {
  double rms_px = 0.0;
  double max_px = 0.0;
};

HomographyFit FitHomography(const std::vector<cv::Point2f>& board_points, const std::vector<cv::Point2f>& image_points) {
  const cv::Mat image_from_board = cv::findHomography(board_points, image_points, 0);
  std::vector<cv::Point2f> mapped;
  cv::perspectiveTransform(board_points, mapped, image_from_board);
  HomographyFit fit;
  double sum = 0.0;
  for (std::size_t i = 0; i < mapped.size(); ++i) {
    const double e = cv::norm(mapped[i] - image_points[i]);
    sum += e * e;
    fit.max_px = std::max(fit.max_px, e);
  }
  fit.rms_px = std::sqrt(sum / static_cast<double>(mapped.size()));
  return fit;
}

// Distance of the middle points of each grid line (the corners of one row
// or column of tag corners, at least 3 of them) from the line through its
// two ends' neighbours: a local straightness that lens distortion barely
// touches. The largest over all lines.
double MaxCollinearity_px(const std::map<int, Eigen::Vector2d>& by_index, const core::CalibrationBoard& board) {
  // Grid point (a, b): a = 2 c + (corner on the right), b = 2 r + (corner on top).
  std::map<std::pair<int, int>, Eigen::Vector2d> grid;
  for (const auto& [index, p] : by_index) {
    const int tag = index / 4;
    const int corner = index % 4;
    const int r = tag / board.cols;
    const int c = tag % board.cols;
    grid[{2 * c + (corner == 1 || corner == 2 ? 1 : 0), 2 * r + (corner >= 2 ? 1 : 0)}] = p;
  }
  double worst = 0.0;
  for (const auto& [key, p] : grid) {
    for (const auto& step : {std::pair<int, int>{1, 0}, std::pair<int, int>{0, 1}}) {
      const auto before = grid.find({key.first - step.first, key.second - step.second});
      const auto after = grid.find({key.first + step.first, key.second + step.second});
      if (before == grid.end() || after == grid.end()) continue;
      const Eigen::Vector2d direction = (after->second - before->second).normalized();
      const Eigen::Vector2d offset = p - before->second;
      worst = std::max(worst, std::abs(direction.x() * offset.y() - direction.y() * offset.x()));
    }
  }
  return worst;
}

TEST(ArucoBoardDetectorTest, KalibrAprilGridPhotos) {
  const std::filesystem::path folder =
      std::filesystem::path(OPTICAP_SHARED_DATA_DIR) / "calib" / "kalibr-aprilgrid-6x6-photos";
  if (!std::filesystem::is_directory(folder)) {
    GTEST_SKIP() << "real test data missing: " << folder << " does not exist";
  }
  core::CalibrationBoard board;
  board.rows = 6;
  board.cols = 6;
  board.tag_family = "tag36h11";
  board.corner_squares = true;
  const std::vector<std::string> names = {"001_half.jpg", "002_half.jpg", "003_half.jpg", "004_half.jpg"};
  const int expected_opencv_tags[] = {36, 36, 36, 21};  // PROVENANCE.md
  for (std::size_t n = 0; n < names.size(); ++n) {
    const cv::Mat grey = cv::imread((folder / names[n]).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(grey.empty()) << names[n];
    // Plain OpenCV, as PROVENANCE.md measured it.
    const cv::Ptr<cv::aruco::DetectorParameters> parameters = cv::aruco::DetectorParameters::create();
    parameters->markerBorderBits = 2;
    parameters->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
    std::vector<std::vector<cv::Point2f>> opencv_corners;
    std::vector<int> opencv_ids;
    cv::aruco::detectMarkers(grey, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11), opencv_corners,
                             opencv_ids, parameters);
    EXPECT_EQ(static_cast<int>(opencv_ids.size()), expected_opencv_tags[n]) << names[n];

    const std::vector<DetectedCorner> detected = DetectKalibrAprilGridCorners(grey, board, BoardDetectorOptions{});
    std::map<int, Eigen::Vector2d> by_index;
    std::map<int, int> corners_per_tag;
    for (const DetectedCorner& corner : detected) {
      EXPECT_TRUE(by_index.emplace(corner.index, corner.position_px).second) << "index " << corner.index << " twice";
      ++corners_per_tag[corner.index / 4];
    }
    for (int id : opencv_ids) EXPECT_EQ(corners_per_tag[id], 4) << names[n] << ": tag " << id << " OpenCV finds";
    // Each tag's corners in the board's order: counter-clockwise about +z,
    // which the camera sees from the printed side, so clockwise in the
    // image (y down): positive signed area with y down flipped.
    int wrong_winding = 0;
    for (const auto& [tag, count] : corners_per_tag) {
      if (count != 4) continue;
      double twice_area = 0.0;
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector2d& a = by_index.at(4 * tag + k);
        const Eigen::Vector2d& b = by_index.at(4 * tag + (k + 1) % 4);
        twice_area += a.x() * b.y() - b.x() * a.y();
      }
      wrong_winding += twice_area > 0.0 ? 1 : 0;  // image y down: counter-clockwise about +z is negative here
    }
    EXPECT_EQ(wrong_winding, 0) << names[n];

    // The board's spacing is not documented: the fit takes the one (0.2 ..
    // 0.4) that explains the corners best; Kalibr's default is 0.3.
    HomographyFit best{1e9, 1e9};
    double best_spacing = 0.0;
    for (double spacing = 0.2; spacing <= 0.4001; spacing += 0.005) {
      board.tag_spacing = spacing;
      const std::vector<core::BoardCorner> corners = board.Corners();
      std::vector<cv::Point2f> board_points, image_points;
      for (const auto& [index, p] : by_index) {
        const Eigen::Vector3d& q = corners[static_cast<std::size_t>(index)].p_in_board;
        board_points.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()));
        image_points.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
      }
      const HomographyFit fit = FitHomography(board_points, image_points);
      if (fit.rms_px < best.rms_px) {
        best = fit;
        best_spacing = spacing;
      }
    }
    const double collinearity = MaxCollinearity_px(by_index, board);
    std::printf("[ photo ] %s: OpenCV %zu tags, ours %zu tags; homography to the board (spacing %.3f): RMS %.2f px, "
                "max %.2f px; grid lines: a corner at most %.2f px off the line through its neighbours\n",
                names[n].c_str(), opencv_ids.size(), corners_per_tag.size(), best_spacing, best.rms_px, best.max_px,
                collinearity);
    // Measured: homography RMS 0.35..0.64 px (the phone's lens distortion
    // and the screen's curvature included), grid lines within 0.36 px.
    EXPECT_LT(best.rms_px, 0.8) << names[n];
    EXPECT_LT(collinearity, 0.5) << names[n];
  }
}

}  // namespace
}  // namespace opticap::detect::internal
