#include "opticap/synthetic/board_rendering.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <utility>
#include <vector>

#include <apriltag/apriltag.h>
#include <gtest/gtest.h>
#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "apriltag_family.h"
#include "aruco_marker_bits.h"
#include "board_texture.h"
#include "opticap/core/error.h"

namespace opticap::synthetic {
namespace {

constexpr double kPi = 3.14159265358979323846;

core::Camera TestCamera(bool distortion) {
  core::Camera camera;
  camera.name = "test";
  camera.image_size = {1280, 1024};
  camera.intrinsics = {900.0, 902.0, 641.3, 509.7, 0.0};
  if (distortion) {
    // Barrel distortion as the rig generator draws it, at the strong end.
    camera.distortion.k1 = -0.12;
    camera.distortion.k2 = 0.04;
    camera.distortion.p1 = 8e-4;
    camera.distortion.p2 = -6e-4;
    camera.distortion.k3 = -0.004;
  }
  camera.cam_from_world = core::Rigid3::Identity();
  return camera;
}

// The board's sheet centred on the camera's optical axis at `distance_m`,
// printed side towards the camera and upright in the image, then turned by
// `tilt_rad` about the board's y axis and `roll_rad` about its normal.
core::Rigid3 BoardFacingCamera(const core::CalibrationBoard& board, double distance_m, double tilt_rad = 0.0,
                               double roll_rad = 0.0) {
  // Board x = camera x, board y = camera -y, board z = camera -z.
  Eigen::Matrix3d cam_from_board_upright;
  cam_from_board_upright << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  const Eigen::Matrix3d rotation = cam_from_board_upright *
                                   Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                   Eigen::AngleAxisd(tilt_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector2d centre = 0.5 * (board.SheetMin_m() + board.SheetMax_m());
  core::Rigid3 cam_from_board;
  cam_from_board.rotation = Eigen::Quaterniond(rotation);
  cam_from_board.translation = Eigen::Vector3d(0.0, 0.0, distance_m) - rotation * Eigen::Vector3d(centre.x(), centre.y(), 0.0);
  return cam_from_board;  // the camera's frame is the world's
}

struct Detection {
  int id = -1;
  Eigen::Vector2d corners_px[4];  // OpenCV's pixel convention
};

// libapriltag on the image, its corners moved to OpenCV's convention
// (libapriltag puts pixel centres at +0.5).
std::vector<Detection> DetectTags(const core::Image& image, const std::string& family_name) {
  internal::AprilTagFamilyPtr family = internal::CreateAprilTagFamily(family_name);
  apriltag_detector_t* detector = apriltag_detector_create();
  apriltag_detector_add_family(detector, family.get());
  detector->quad_decimate = 1.0f;
  detector->quad_sigma = 0.0f;
  detector->nthreads = 1;
  detector->refine_edges = true;
  std::vector<std::uint8_t> pixels(image.Bytes().begin(), image.Bytes().end());
  image_u8_t frame{image.Width(), image.Height(), image.Width(), pixels.data()};
  zarray_t* found = apriltag_detector_detect(detector, &frame);
  std::vector<Detection> detections;
  for (int i = 0; i < zarray_size(found); ++i) {
    apriltag_detection_t* detection = nullptr;
    zarray_get(found, i, &detection);
    Detection d;
    d.id = detection->id;
    for (int c = 0; c < 4; ++c) d.corners_px[c] = {detection->p[c][0] - 0.5, detection->p[c][1] - 0.5};
    detections.push_back(d);
  }
  apriltag_detections_destroy(found);
  apriltag_detector_destroy(detector);
  return detections;
}

struct CornerErrors {
  int tags_expected = 0;
  int tags_found = 0;
  int wrong_ids = 0;
  double max_px = 0.0;
  double rms_px = 0.0;
  Eigen::Vector2d mean_px = Eigen::Vector2d::Zero();
};

CornerErrors CompareTags(const std::vector<Detection>& detections, const std::vector<ProjectedCorner>& truth,
                         const core::CalibrationBoard& board) {
  std::map<std::pair<int, int>, Eigen::Vector2d> truth_by_key;
  for (const ProjectedCorner& corner : truth) {
    EXPECT_TRUE(corner.visible) << "tag " << corner.tag_id << " corner " << corner.corner;
    truth_by_key[{corner.tag_id, corner.corner}] = corner.uv_px;
  }
  CornerErrors errors;
  errors.tags_expected = board.rows * board.cols;
  double sum_squares = 0.0;
  int count = 0;
  for (const Detection& detection : detections) {
    if (detection.id < board.first_tag_id || detection.id >= board.first_tag_id + errors.tags_expected) {
      ++errors.wrong_ids;
      continue;
    }
    ++errors.tags_found;
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector2d error = detection.corners_px[c] - truth_by_key.at({detection.id, c});
      errors.max_px = std::max(errors.max_px, error.norm());
      errors.mean_px += error;
      sum_squares += error.squaredNorm();
      ++count;
    }
  }
  if (count > 0) {
    errors.rms_px = std::sqrt(sum_squares / count);
    errors.mean_px /= count;
  }
  return errors;
}

void Report(const char* name, const CornerErrors& errors) {
  std::printf("[ accuracy ] %s: %d/%d tags, corner error max %.4f px, RMS %.4f px, mean (%+.4f, %+.4f) px\n", name,
              errors.tags_found, errors.tags_expected, errors.max_px, errors.rms_px, errors.mean_px.x(),
              errors.mean_px.y());
}

CornerErrors RenderAndDetect(const core::Camera& camera, const core::CalibrationBoard& board,
                             const core::Rigid3& world_from_board, std::uint64_t seed) {
  SeededRandom random(seed);
  core::Image image;
  RenderBoardImage(camera, board, world_from_board, BoardImagingOptions{}, random, image);
  return CompareTags(DetectTags(image, board.tag_family), ProjectBoardCorners(camera, board, world_from_board), board);
}

TEST(BoardRenderingTest, FamilyLayoutsMatchLibapriltag) {
  for (const core::AprilTagFamilyLayout& layout : core::AprilTagFamilies()) {
    const internal::AprilTagFamilyPtr family = internal::CreateAprilTagFamily(layout.name);
    EXPECT_EQ(std::string(family->name), layout.name);
    EXPECT_EQ(static_cast<int>(family->ncodes), layout.code_count) << layout.name;
    EXPECT_EQ(family->width_at_border, layout.width_at_border) << layout.name;
    EXPECT_EQ(family->total_width, layout.total_width) << layout.name;
    EXPECT_EQ(family->reversed_border, layout.reversed_border) << layout.name;
  }
}

TEST(BoardRenderingTest, TagModulesAreLibapriltagsOwnImage) {
  for (const char* name : {"tag36h11", "tag25h9", "tag16h5", "tagStandard41h12", "tagCircle21h7"}) {
    core::CalibrationBoard board;
    board.tag_family = name;
    board.rows = 1;
    board.cols = 1;
    board.tag_spacing = 1.0;
    const internal::AprilTagFamilyPtr family = internal::CreateAprilTagFamily(name);
    for (int id : {0, 1, 7, 29}) {
      image_u8_t* reference = apriltag_to_image(family.get(), id);
      const std::vector<std::uint8_t> modules = internal::TagModules(board, id);
      const int total = family->total_width;
      ASSERT_EQ(reference->width, total);
      const int start = (total - family->width_at_border) / 2;
      // Where libapriltag draws white, so do we; where it leaves black we
      // agree too, except outside a reversed border's black ring, where a
      // printed tag shows paper.
      const int inked_min = family->reversed_border ? start - 1 : 0;
      const int inked_max = family->reversed_border ? start + family->width_at_border : total - 1;
      int differences = 0;
      for (int y = 0; y < total; ++y) {
        for (int x = 0; x < total; ++x) {
          const bool reference_white = reference->buf[y * reference->stride + x] != 0;
          const bool white = modules[static_cast<std::size_t>(y * total + x)] != 0;
          const bool inked_area = x >= inked_min && x <= inked_max && y >= inked_min && y <= inked_max;
          if (reference_white && !white) ++differences;
          if (!reference_white && white && inked_area) ++differences;
        }
      }
      EXPECT_EQ(differences, 0) << name << " id " << id;
      std::free(reference->buf);
      std::free(reference);
    }
  }
}

// libapriltag's corners scatter about the truth by up to ~0.35 px even on
// an exact image: its edge refinement reads whole pixels at 0.25 px steps
// along each edge's normal, so an edge's error depends on its sub-pixel
// phase (worst along the pixel grid or its diagonals). The truth and the
// corner order are checked by every tag's id and corners matching, with no
// mean offset and an RMS well under 0.1 px; the renderer's own accuracy by
// EdgesSitWhereTheyProject and the chessboard below.
constexpr double kAprilTagMaxError_px = 0.4;
constexpr double kAprilTagRmsError_px = 0.1;
constexpr double kAprilTagMeanError_px = 0.03;

void ExpectAprilTagAccuracy(const CornerErrors& errors) {
  EXPECT_EQ(errors.tags_found, errors.tags_expected);
  EXPECT_EQ(errors.wrong_ids, 0);
  EXPECT_LT(errors.rms_px, kAprilTagRmsError_px);
  EXPECT_LT(errors.max_px, kAprilTagMaxError_px);
  EXPECT_LT(errors.mean_px.norm(), kAprilTagMeanError_px);
}

TEST(BoardRenderingTest, FrontalBoardWithoutDistortionIsDetectedExactly) {
  const core::CalibrationBoard board;
  const core::Camera camera = TestCamera(false);
  const CornerErrors errors = RenderAndDetect(camera, board, BoardFacingCamera(board, 1.0, 0.0, 0.1), 1);
  Report("frontal, no distortion", errors);
  ExpectAprilTagAccuracy(errors);
  // A frontal board (rolled a little, as a hand holds it, so that its edges
  // do not all share one sub-pixel phase): every corner within 0.1 px.
  EXPECT_LT(errors.max_px, 0.1);
}

TEST(BoardRenderingTest, FrontalBoardWithDistortionIsDetectedExactly) {
  const core::CalibrationBoard board;
  const core::Camera camera = TestCamera(true);
  const CornerErrors errors = RenderAndDetect(camera, board, BoardFacingCamera(board, 1.0, 0.0, -0.1), 3);
  Report("frontal, distortion", errors);
  ExpectAprilTagAccuracy(errors);
}

TEST(BoardRenderingTest, TiltedBoardIsDetectedExactly) {
  const core::CalibrationBoard board;
  for (bool distortion : {false, true}) {
    const core::Camera camera = TestCamera(distortion);
    const CornerErrors errors =
        RenderAndDetect(camera, board, BoardFacingCamera(board, 1.0, 40.0 * kPi / 180.0, 0.4), 4);
    Report(distortion ? "tilted 40 deg, distortion" : "tilted 40 deg, no distortion", errors);
    ExpectAprilTagAccuracy(errors);
  }
}

TEST(BoardRenderingTest, OtherFamiliesDecode) {
  // (tag16h5, with its small Hamming distance, also reports false tags.)
  for (const char* name : {"tag25h9", "tag36h10", "tagStandard41h12"}) {
    core::CalibrationBoard board;
    board.tag_family = name;
    board.rows = 3;
    board.cols = 4;
    board.tag_size_m = 0.1;
    board.tag_spacing = 1.0;
    board.first_tag_id = 5;
    const core::Camera camera = TestCamera(true);
    const CornerErrors errors = RenderAndDetect(camera, board, BoardFacingCamera(board, 1.2, 0.3, 0.2), 6);
    Report(name, errors);
    ExpectAprilTagAccuracy(errors);
  }
}

// The box filter checked without a detector: across a straight edge
// between paper and ink, the sum of the pixels' ink fractions along a row
// places the edge exactly (the blur is symmetric and keeps the sum).
TEST(BoardRenderingTest, EdgesSitWhereTheyProject) {
  const core::CalibrationBoard board;
  const core::Camera camera = TestCamera(false);
  BoardImagingOptions options;
  options.noise = false;
  double max_error = 0.0;
  double sum_squares = 0.0;
  int count = 0;
  for (double shift_px = 0.0; shift_px < 1.0; shift_px += 0.125) {
    // Frontal and along the pixel grid, moved by a fraction of a pixel.
    core::Rigid3 world_from_board = BoardFacingCamera(board, 1.1);
    world_from_board.translation.x() += shift_px * 1.1 / camera.intrinsics.fx_px;
    SeededRandom random(1);
    core::Image image;
    RenderBoardImage(camera, board, world_from_board, options, random, image);
    for (int tag = 0; tag < 3; ++tag) {
      // The left edge of a tag's black border, halfway up: paper to its
      // left for 16 px, ink to its right for 8 px.
      const Eigen::Vector3d edge_in_board(tag * board.Pitch_m(), 0.5 * board.tag_size_m, 0.0);
      const Eigen::Vector2d edge_px = *camera.ProjectToPixel(world_from_board * edge_in_board);
      const int row = static_cast<int>(std::lround(edge_px.y()));
      const int first = static_cast<int>(std::lround(edge_px.x())) - 5;
      const int last = static_cast<int>(std::lround(edge_px.x())) + 5;
      double paper = 0.0;
      for (int x = first; x <= last; ++x) {
        paper += (image.At(x, row) - options.black_level * 255.0) / ((options.white_level - options.black_level) * 255.0);
      }
      const double error = (first - 0.5 + paper) - edge_px.x();
      max_error = std::max(max_error, std::abs(error));
      sum_squares += error * error;
      ++count;
    }
  }
  std::printf("[ accuracy ] edge position from one row's intensities: max %.4f px, RMS %.4f px\n", max_error,
              std::sqrt(sum_squares / count));
  // 11 pixels of 8-bit rounding leave about 0.005 px RMS.
  EXPECT_LT(max_error, 0.02);
  EXPECT_LT(std::sqrt(sum_squares / count), 0.008);
}

TEST(BoardRenderingTest, ChessboardCornersAreFoundWithinATenthOfAPixel) {
  core::CalibrationBoard board;
  board.kind = core::BoardKind::kChessboard;
  board.rows = 7;
  board.cols = 10;
  board.tag_size_m = 0.06;
  for (bool distortion : {false, true}) {
    const core::Camera camera = TestCamera(distortion);
    const core::Rigid3 world_from_board = BoardFacingCamera(board, 1.0, 30.0 * kPi / 180.0, 0.1);
    SeededRandom random(5);
    core::Image image;
    RenderBoardImage(camera, board, world_from_board, BoardImagingOptions{}, random, image);
    const cv::Mat gray(image.Height(), image.Width(), CV_8UC1, image.Bytes().data());
    std::vector<cv::Point2f> found;
    const cv::Size pattern(board.cols - 1, board.rows - 1);
    ASSERT_TRUE(cv::findChessboardCorners(gray, pattern, found, cv::CALIB_CB_ADAPTIVE_THRESH)) << distortion;
    cv::cornerSubPix(gray, found, cv::Size(8, 8), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
    const std::vector<ProjectedCorner> truth = ProjectBoardCorners(camera, board, world_from_board);
    ASSERT_EQ(found.size(), truth.size());
    // OpenCV may start from either end of a symmetric pattern: match each
    // found corner to the nearest true one.
    double max_error = 0.0;
    double sum_squares = 0.0;
    for (const cv::Point2f& point : found) {
      double best = 1e9;
      for (const ProjectedCorner& corner : truth) {
        EXPECT_TRUE(corner.visible);
        best = std::min(best, (Eigen::Vector2d(point.x, point.y) - corner.uv_px).norm());
      }
      max_error = std::max(max_error, best);
      sum_squares += best * best;
    }
    std::printf("[ accuracy ] chessboard tilted 30 deg%s: %zu corners, error max %.4f px, RMS %.4f px\n",
                distortion ? ", distortion" : "", found.size(), max_error, std::sqrt(sum_squares / found.size()));
    EXPECT_LT(max_error, 0.1);
  }
}

TEST(BoardRenderingTest, ArucoDictionariesMatchOpenCv) {
  for (const core::ArucoDictionaryLayout& layout : core::ArucoDictionaries()) {
    const cv::Ptr<cv::aruco::Dictionary> dictionary =
        cv::aruco::getPredefinedDictionary(static_cast<int>(layout.dictionary));
    EXPECT_EQ(dictionary->markerSize, layout.marker_bits) << layout.name;
    EXPECT_EQ(dictionary->bytesList.rows, layout.code_count) << layout.name;
  }
  EXPECT_EQ(static_cast<int>(core::ArucoDictionary::k6x6_250), cv::aruco::DICT_6X6_250);
  EXPECT_EQ(static_cast<int>(core::ArucoDictionary::kAprilTag36h11), cv::aruco::DICT_APRILTAG_36h11);
}

TEST(BoardRenderingTest, ArucoMarkerModulesAreOpenCvsDrawing) {
  for (core::ArucoDictionary dictionary :
       {core::ArucoDictionary::k4x4_50, core::ArucoDictionary::k5x5_100, core::ArucoDictionary::k7x7_1000,
        core::ArucoDictionary::kAprilTag36h11}) {
    const int cells = core::ArucoDictionaryInfo(dictionary).marker_bits + 2;
    for (int id : {0, 1, 17, 29}) {
      const std::vector<std::uint8_t> modules = internal::ArucoMarkerModules(dictionary, id);
      ASSERT_EQ(modules.size(), static_cast<std::size_t>(cells * cells));
      cv::Mat drawn;
      cv::aruco::getPredefinedDictionary(static_cast<int>(dictionary))->drawMarker(id, cells * 10, drawn, 1);
      int differences = 0;
      for (int y = 0; y < cells; ++y) {
        for (int x = 0; x < cells; ++x) {
          const bool white = drawn.at<std::uint8_t>(y * 10 + 5, x * 10 + 5) > 127;
          if (white != (modules[static_cast<std::size_t>(y * cells + x)] != 0)) ++differences;
        }
      }
      EXPECT_EQ(differences, 0) << core::ArucoDictionaryName(dictionary) << " id " << id;
    }
  }
  EXPECT_THROW(internal::ArucoMarkerModules(core::ArucoDictionary::k4x4_50, 50), core::Error);
}

// The board as OpenCV 4.6's CharucoBoard::draw prints it, 80 px a square:
// the reflectance at each pixel's centre, and what OpenCV drew there.
// Returns the pixels that disagree (OpenCV's clearly black or white) and
// counts OpenCV's grey pixels in `grey`.
int CompareWithOpenCvDrawing(const core::CalibrationBoard& board, const cv::Mat& drawn, int rows_drawn, int& grey) {
  const internal::BoardTexture texture(board);
  constexpr int kSquare_px = 80;
  int differences = 0;
  grey = 0;
  for (int v = 0; v < board.rows * kSquare_px; ++v) {
    for (int u = 0; u < board.cols * kSquare_px; ++u) {
      // The drawing's lower board.rows rows of squares are this board.
      const int drawn_v = v + (rows_drawn - board.rows) * kSquare_px;
      const int level = drawn.at<std::uint8_t>(drawn_v, u);
      if (level > 64 && level < 192) {
        ++grey;
        continue;
      }
      const double x = (u + 0.5) / kSquare_px * board.tag_size_m;
      const double y = board.rows * board.tag_size_m - (v + 0.5) / kSquare_px * board.tag_size_m;
      if ((texture.Reflectance(x, y) > 0.5f) != (level >= 192)) ++differences;
    }
  }
  return differences;
}

TEST(BoardRenderingTest, CharucoTextureIsOpenCvsDrawing) {
  // Squares of 80 px and markers of 60 px (6 cells of 10 px) leave OpenCV's
  // drawing no rounding to do.
  for (int rows : {4, 5, 6, 7}) {
    core::CalibrationBoard board;
    board.kind = core::BoardKind::kCharuco;
    board.rows = rows;
    board.cols = rows < 6 ? 5 : 6;  // odd and even columns too
    board.tag_size_m = 0.04;
    board.marker_size_m = 0.03;
    board.aruco_dictionary = core::ArucoDictionary::k4x4_50;
    board.first_tag_id = 0;
    const cv::Ptr<cv::aruco::CharucoBoard> opencv = cv::aruco::CharucoBoard::create(
        board.cols, rows, 0.04f, 0.03f, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50));
    cv::Mat drawn;
    opencv->draw(cv::Size(board.cols * 80, rows * 80), drawn, 0, 1);
    int grey = 0;
    EXPECT_EQ(CompareWithOpenCvDrawing(board, drawn, rows, grey), 0) << rows << " rows";
    EXPECT_LT(grey, board.cols * rows * 80 * 80 / 100) << rows << " rows";

    // OpenCV up to 4.5 laid out an even number of rows as 4.6 lays out one
    // more row with the top row cut off, its markers' ids taken by that row.
    if (rows % 2 == 1) continue;
    board.legacy_layout = true;
    const cv::Ptr<cv::aruco::CharucoBoard> taller = cv::aruco::CharucoBoard::create(
        board.cols, rows + 1, 0.04f, 0.03f, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50));
    taller->draw(cv::Size(board.cols * 80, (rows + 1) * 80), drawn, 0, 1);
    board.first_tag_id = board.cols / 2;  // the cut row's markers
    EXPECT_EQ(CompareWithOpenCvDrawing(board, drawn, rows + 1, grey), 0) << rows << " rows, legacy";
    board.legacy_layout = false;
    EXPECT_GT(CompareWithOpenCvDrawing(board, drawn, rows + 1, grey), 1000) << "the layouts differ";
  }
}

struct CharucoResult {
  int markers_expected = 0;
  int markers_found = 0;
  int markers_wrong = 0;
  double marker_max_px = 0.0;
  int corners_expected = 0;
  int corners_found = 0;
  double corner_max_px = 0.0;
  double corner_rms_px = 0.0;
  Eigen::Vector2d corner_mean_px = Eigen::Vector2d::Zero();
};

// OpenCV aruco on a rendered ChArUco board: markers (their corners against
// the truth), then interpolateCornersCharuco on OpenCV's own board
// description with the board's ids.
CharucoResult DetectCharuco(const core::Camera& camera, const core::CalibrationBoard& board,
                            const core::Rigid3& world_from_board, std::uint64_t seed) {
  SeededRandom random(seed);
  core::Image image;
  RenderBoardImage(camera, board, world_from_board, BoardImagingOptions{}, random, image);
  const cv::Mat grey(image.Height(), image.Width(), CV_8UC1, image.Bytes().data());
  const cv::Ptr<cv::aruco::Dictionary> dictionary =
      cv::aruco::getPredefinedDictionary(static_cast<int>(board.aruco_dictionary));
  std::vector<std::vector<cv::Point2f>> marker_corners;
  std::vector<int> marker_ids;
  const cv::Ptr<cv::aruco::DetectorParameters> parameters = cv::aruco::DetectorParameters::create();
  cv::aruco::detectMarkers(grey, dictionary, marker_corners, marker_ids, parameters);

  CharucoResult result;
  result.markers_expected = board.CharucoMarkerCount();
  const double s = board.tag_size_m;
  const double m = board.marker_size_m;
  const double offset = 0.5 * (s - m);
  std::map<int, Eigen::Vector2d> lower_left;  // marker id -> its square's lower-left corner
  for (int row = 0; row < board.rows; ++row) {
    for (int col = 0; col < board.cols; ++col) {
      const int id = board.CharucoMarkerId(col, row);
      if (id >= 0) lower_left[id] = Eigen::Vector2d(col * s + offset, row * s + offset);
    }
  }
  for (std::size_t i = 0; i < marker_ids.size(); ++i) {
    const auto found = lower_left.find(marker_ids[i]);
    if (found == lower_left.end()) {
      ++result.markers_wrong;
      continue;
    }
    ++result.markers_found;
    // OpenCV's marker corners: upper left, upper right, lower right, lower left.
    const Eigen::Vector2d p = found->second;
    const Eigen::Vector2d in_board[4] = {{p.x(), p.y() + m}, {p.x() + m, p.y() + m}, {p.x() + m, p.y()}, p};
    for (int c = 0; c < 4; ++c) {
      const Eigen::Vector2d truth =
          *camera.ProjectToPixel(world_from_board * Eigen::Vector3d(in_board[c].x(), in_board[c].y(), 0.0));
      const cv::Point2f& corner = marker_corners[i][static_cast<std::size_t>(c)];
      result.marker_max_px = std::max(result.marker_max_px, (Eigen::Vector2d(corner.x, corner.y) - truth).norm());
    }
  }

  const cv::Ptr<cv::aruco::CharucoBoard> opencv = cv::aruco::CharucoBoard::create(
      board.cols, board.rows, static_cast<float>(s), static_cast<float>(m), dictionary);
  for (int& id : opencv->ids) id += board.first_tag_id;
  std::vector<cv::Point2f> corners;
  std::vector<int> corner_ids;
  if (!marker_ids.empty()) {
    cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, grey, opencv, corners, corner_ids);
  }
  const std::vector<ProjectedCorner> truth = ProjectBoardCorners(camera, board, world_from_board);
  for (const ProjectedCorner& corner : truth) result.corners_expected += corner.visible ? 1 : 0;
  double sum_squares = 0.0;
  for (std::size_t i = 0; i < corner_ids.size(); ++i) {
    const ProjectedCorner& expected = truth.at(static_cast<std::size_t>(corner_ids[i]));
    EXPECT_EQ(expected.corner, corner_ids[i]);
    const Eigen::Vector2d error = Eigen::Vector2d(corners[i].x, corners[i].y) - expected.uv_px;
    ++result.corners_found;
    result.corner_max_px = std::max(result.corner_max_px, error.norm());
    result.corner_mean_px += error;
    sum_squares += error.squaredNorm();
  }
  if (result.corners_found > 0) {
    result.corner_rms_px = std::sqrt(sum_squares / result.corners_found);
    result.corner_mean_px /= result.corners_found;
  }
  return result;
}

void ReportCharuco(const std::string& name, const CharucoResult& r) {
  std::printf("[ accuracy ] ChArUco %s: %d/%d markers (%d wrong), marker corners max %.3f px; %d/%d corners, "
              "max %.3f px, RMS %.3f px, mean (%+.3f, %+.3f) px\n",
              name.c_str(), r.markers_found, r.markers_expected, r.markers_wrong, r.marker_max_px, r.corners_found,
              r.corners_expected, r.corner_max_px, r.corner_rms_px, r.corner_mean_px.x(), r.corner_mean_px.y());
}

TEST(BoardRenderingTest, CharucoBoardsAreDetectedByOpenCvAruco) {
  struct Case {
    int rows, cols;
    core::ArucoDictionary dictionary;
    int first_id;
    double tilt_deg;
  };
  const Case cases[] = {
      {6, 9, core::ArucoDictionary::k5x5_100, 0, 0.0},
      {5, 7, core::ArucoDictionary::k6x6_250, 20, 35.0},
      {8, 11, core::ArucoDictionary::kAprilTag36h11, 3, 25.0},
  };
  for (const Case& c : cases) {
    core::CalibrationBoard board;
    board.kind = core::BoardKind::kCharuco;
    board.rows = c.rows;
    board.cols = c.cols;
    board.tag_size_m = 0.05;
    board.marker_size_m = 0.037;
    board.aruco_dictionary = c.dictionary;
    board.first_tag_id = c.first_id;
    for (bool distortion : {false, true}) {
      const core::Camera camera = TestCamera(distortion);
      const CharucoResult r =
          DetectCharuco(camera, board, BoardFacingCamera(board, 0.9, c.tilt_deg * kPi / 180.0, 0.15), 11);
      ReportCharuco(std::to_string(c.rows) + "x" + std::to_string(c.cols) + " " +
                        std::string(core::ArucoDictionaryName(c.dictionary)) + " tilt " +
                        std::to_string(static_cast<int>(c.tilt_deg)) + (distortion ? ", distortion" : ""),
                    r);
      EXPECT_EQ(r.markers_found, r.markers_expected);
      EXPECT_EQ(r.markers_wrong, 0);
      EXPECT_EQ(r.corners_found, r.corners_expected);
      // OpenCV's own corners: the markers' unrefined (from their contours),
      // the ChArUco corners after OpenCV's cornerSubPix, which leaves them
      // half a pixel off along both axes (detect/ corrects that).
      EXPECT_LT(r.marker_max_px, 1.5);
      EXPECT_LT(r.corner_max_px, 1.0);
      EXPECT_NEAR(r.corner_mean_px.x(), 0.5, 0.1);
      EXPECT_NEAR(r.corner_mean_px.y(), 0.5, 0.1);
    }
  }
}

TEST(BoardRenderingTest, KalibrAprilGridIsReadByOpenCvAruco) {
  core::CalibrationBoard board;
  board.corner_squares = true;
  board.rows = 5;
  board.cols = 6;
  board.tag_spacing = 0.3;
  const core::Camera camera = TestCamera(true);
  const core::Rigid3 world_from_board = BoardFacingCamera(board, 1.0, 0.4, 0.2);
  SeededRandom random(2);
  core::Image image;
  RenderBoardImage(camera, board, world_from_board, BoardImagingOptions{}, random, image);
  // Stock libapriltag reads no tag of Kalibr's print.
  EXPECT_TRUE(DetectTags(image, board.tag_family).empty());
  const cv::Mat grey(image.Height(), image.Width(), CV_8UC1, image.Bytes().data());
  const cv::Ptr<cv::aruco::DetectorParameters> parameters = cv::aruco::DetectorParameters::create();
  parameters->markerBorderBits = 2;
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(grey, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11), corners, ids,
                           parameters);
  EXPECT_EQ(ids.size(), 30u);
  const std::vector<ProjectedCorner> truth = ProjectBoardCorners(camera, board, world_from_board);
  // For each OpenCV corner k, the board corner it lies nearest.
  int order_counts[4][4] = {};
  double max_error = 0.0;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    ASSERT_GE(ids[i], 0);
    ASSERT_LT(ids[i], 30);
    for (int k = 0; k < 4; ++k) {
      int best = -1;
      double best_distance = 1e9;
      for (int c = 0; c < 4; ++c) {
        const Eigen::Vector2d truth_px = truth[static_cast<std::size_t>(4 * ids[i] + c)].uv_px;
        const cv::Point2f& p = corners[i][static_cast<std::size_t>(k)];
        const double distance = (Eigen::Vector2d(p.x, p.y) - truth_px).norm();
        if (distance < best_distance) {
          best_distance = distance;
          best = c;
        }
      }
      ++order_counts[k][best];
      max_error = std::max(max_error, best_distance);
    }
  }
  // OpenCV's corners 0..3 are the board's (libapriltag's) 1, 0, 3, 2: its
  // tag36h11 bit images are libapriltag's mirrored.
  const int expected_corner[4] = {1, 0, 3, 2};
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(order_counts[k][expected_corner[k]], static_cast<int>(ids.size())) << "OpenCV corner " << k;
  }
  // Unrefined: OpenCV's contour corners sit poorly at the X-corners where
  // a tag meets its corner squares (detect/ refines them).
  std::printf("[ accuracy ] Kalibr AprilGrid through OpenCV aruco, unrefined: max %.3f px\n", max_error);
  EXPECT_LT(max_error, 5.0);
}

// Without blur or noise, a frontal view maps each pixel to a square of the
// board plane: every pixel must be the exact mean of the texture over it
// (BoardTexture's areas, which CharucoTextureIsOpenCvsDrawing checks against
// OpenCV). Also at the pose that puts edges exactly on pixel boundaries,
// where the renderer's shortcut for pixels of one region must agree with
// the texture to the last bit.
TEST(BoardRenderingTest, FrontalPixelsAreTheTexturesExactMeans) {
  core::Camera camera;
  camera.name = "test";
  camera.image_size = {800, 640};
  camera.intrinsics = {700.0, 700.0, 400.0, 320.0, 0.0};
  camera.cam_from_world = core::Rigid3::Identity();
  std::vector<core::CalibrationBoard> boards(4);
  boards[0].rows = 3;
  boards[0].cols = 4;
  boards[0].corner_squares = true;
  boards[0].tag_spacing = 0.3;
  boards[1].kind = core::BoardKind::kCharuco;
  boards[1].rows = 4;
  boards[1].cols = 5;
  boards[1].tag_size_m = 0.06;
  boards[1].marker_size_m = 0.045;
  boards[2].rows = 3;
  boards[2].cols = 4;
  boards[3].kind = core::BoardKind::kChessboard;
  boards[3].rows = 5;
  boards[3].cols = 6;
  boards[3].tag_size_m = 0.05;
  BoardImagingOptions options;
  options.noise = false;
  options.psf_sigma_px = 0.0;
  options.format = core::PixelFormat::kMono16;
  const double pixel_m = 0.8 / 700.0;  // at 0.8 m
  for (const core::CalibrationBoard& board : boards) {
    const internal::BoardTexture texture(board);
    for (const Eigen::Vector2d& shift : {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1.3e-4, 2.1e-4)}) {
      core::Rigid3 world_from_board = BoardFacingCamera(board, 0.8);
      world_from_board.translation.head<2>() += shift;
      SeededRandom random(1);
      core::Image image;
      RenderBoardImage(camera, board, world_from_board, options, random, image);
      int wrong = 0;
      double worst = 0.0;
      for (int v = 0; v < camera.image_size.height_px; ++v) {
        for (int u = 0; u < camera.image_size.width_px; ++u) {
          // Board x = camera x, board y = -camera y.
          const double x0 = (u - 0.5 - 400.0) * pixel_m - world_from_board.translation.x();
          const double y1 = world_from_board.translation.y() - (v - 0.5 - 320.0) * pixel_m;
          internal::BoardPolygon patch;
          patch.count = 4;
          patch.vertices[0] = {x0, y1 - pixel_m};
          patch.vertices[1] = {x0 + pixel_m, y1 - pixel_m};
          patch.vertices[2] = {x0 + pixel_m, y1};
          patch.vertices[3] = {x0, y1};
          const double area = pixel_m * pixel_m;
          const double sheet = texture.SheetArea(patch);
          const double ink = std::min(sheet, texture.InkArea(patch));
          const double level = (options.background_level * (area - sheet) + options.white_level * (sheet - ink) +
                                options.black_level * ink) /
                               area;
          const double error = std::abs(image.At(u, v) / 65535.0 - level);
          worst = std::max(worst, error);
          wrong += error > 1e-3 ? 1 : 0;
        }
      }
      EXPECT_EQ(wrong, 0) << core::BoardKindName(board.kind) << (board.corner_squares ? " (Kalibr)" : "")
                          << ", shift " << shift.transpose() << ": worst " << worst;
    }
  }
}

TEST(BoardRenderingTest, SameSeedGivesTheSameBytes) {
  const core::CalibrationBoard board;
  const core::Camera camera = TestCamera(true);
  const core::Rigid3 world_from_board = BoardFacingCamera(board, 1.5, 0.3, 0.2);
  core::Image first, second, other;
  SeededRandom a(42), b(42), c(43);
  RenderBoardImage(camera, board, world_from_board, BoardImagingOptions{}, a, first);
  RenderBoardImage(camera, board, world_from_board, BoardImagingOptions{}, b, second);
  RenderBoardImage(camera, board, world_from_board, BoardImagingOptions{}, c, other);
  EXPECT_TRUE(first == second);
  EXPECT_FALSE(first == other);

  BoardImagingOptions quiet;
  quiet.noise = false;
  quiet.format = core::PixelFormat::kMono16;
  RenderBoardImage(camera, board, world_from_board, quiet, a, first);
  RenderBoardImage(camera, board, world_from_board, quiet, c, second);
  EXPECT_TRUE(first == second);
  EXPECT_EQ(first.Format(), core::PixelFormat::kMono16);
}

TEST(BoardRenderingTest, LevelsFollowTheOptions) {
  const core::CalibrationBoard board;
  const core::Camera camera = TestCamera(false);
  BoardImagingOptions options;
  options.noise = false;
  options.psf_sigma_px = 0.0;
  SeededRandom random(1);
  core::Image image;
  const core::Rigid3 world_from_board = BoardFacingCamera(board, 1.0);
  RenderBoardImage(camera, board, world_from_board, options, random, image);
  EXPECT_EQ(image.At(2, 2), std::lround(0.25 * 255));  // background in the image corner
  // The white margin and a black tag border, away from edges.
  const std::vector<ProjectedCorner> corners = ProjectBoardCorners(camera, board, world_from_board);
  const Eigen::Vector2d lower_left = corners[0].uv_px;  // tag 0, corner 0
  EXPECT_EQ(image.At(static_cast<int>(lower_left.x()) - 6, static_cast<int>(lower_left.y()) + 6),
            std::lround(0.85 * 255));
  EXPECT_EQ(image.At(static_cast<int>(lower_left.x()) + 4, static_cast<int>(lower_left.y()) - 4),
            std::lround(0.08 * 255));

  // Seen from behind: the plain back, no tags.
  const core::Rigid3 flipped =
      world_from_board * core::Rigid3{Eigen::Quaterniond(Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitY())),
                                      Eigen::Vector3d(0.8, 0.0, 0.0)};
  RenderBoardImage(camera, board, flipped, options, random, image);
  EXPECT_EQ(image.At(640, 512), std::lround(0.5 * (0.85 + 0.08) * 255));
  EXPECT_TRUE(DetectTags(image, board.tag_family).empty());
  for (const ProjectedCorner& corner : ProjectBoardCorners(camera, board, flipped)) EXPECT_FALSE(corner.visible);
}

TEST(BoardRenderingTest, CornersOutsideTheImageOrBehindTheCameraAreNotVisible) {
  const core::CalibrationBoard board;
  const core::Camera camera = TestCamera(true);
  // Shifted right so that part of the board leaves the image.
  core::Rigid3 world_from_board = BoardFacingCamera(board, 1.0);
  world_from_board.translation.x() += 0.6;
  int visible = 0;
  for (const ProjectedCorner& corner : ProjectBoardCorners(camera, board, world_from_board)) {
    if (corner.visible) {
      ++visible;
      EXPECT_TRUE(camera.InImage(corner.uv_px));
    } else {
      EXPECT_FALSE(corner.uv_px.x() < 1280 - 0.5 - kCornerImageMargin_px && corner.uv_px.x() > 2.5);
    }
  }
  EXPECT_GT(visible, 0);
  EXPECT_LT(visible, board.CornerCount());
  // Behind the camera: no pixel at all.
  world_from_board.translation.z() = -2.0;
  for (const ProjectedCorner& corner : ProjectBoardCorners(camera, board, world_from_board)) {
    EXPECT_FALSE(corner.visible);
    EXPECT_TRUE(std::isnan(corner.uv_px.x()));
  }
}

TEST(BoardRenderingTest, OptionsAreChecked) {
  BoardImagingOptions options;
  EXPECT_NO_THROW(options.Check());
  options.black_level = 0.9;
  EXPECT_THROW(options.Check(), core::Error);
  options = {};
  options.supersampling = 0;
  EXPECT_THROW(options.Check(), core::Error);
  options = {};
  options.psf_sigma_px = -1.0;
  EXPECT_THROW(options.Check(), core::Error);
  options = {};
  options.noise_sigma = std::nan("");
  EXPECT_THROW(options.Check(), core::Error);
}

}  // namespace
}  // namespace opticap::synthetic
