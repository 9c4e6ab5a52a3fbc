#include "aruco_board_detector.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>

#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/imgproc.hpp>

#include "opticap/core/error.h"

namespace opticap::detect::internal {

// Helpers in a named namespace: the library builds in batches (unity build).
namespace aruco_detail {

struct Markers {
  std::vector<std::vector<cv::Point2f>> corners;  // OpenCV's order: upper left, then clockwise in the image
  std::vector<int> ids;
};

Markers DetectMarkers(const cv::Mat& grey, const cv::Ptr<cv::aruco::Dictionary>& dictionary, int border_bits) {
  const cv::Ptr<cv::aruco::DetectorParameters> parameters = cv::aruco::DetectorParameters::create();
  parameters->markerBorderBits = border_bits;
  // The markers' own corners only seed what follows (ChArUco's
  // interpolation, the AprilGrid's X-corner refinement).
  parameters->cornerRefinementMethod = cv::aruco::CORNER_REFINE_NONE;
  Markers markers;
  cv::aruco::detectMarkers(grey, dictionary, markers.corners, markers.ids, parameters);
  return markers;
}

double SideLength_px(const std::vector<cv::Point2f>& quad) {
  double sum = 0.0;
  for (std::size_t k = 0; k < 4; ++k) sum += cv::norm(quad[(k + 1) % 4] - quad[k]);
  return 0.25 * sum;
}

bool Inside(const cv::Mat& grey, const cv::Point2f& p, double margin) {
  return p.x >= margin && p.y >= margin && p.x <= grey.cols - 1 - margin && p.y <= grey.rows - 1 - margin;
}

void RefineOne(const cv::Mat& grey, cv::Point2f& point, int half_window_px) {
  if (half_window_px < 2 || !Inside(grey, point, half_window_px + 2)) return;
  std::vector<cv::Point2f> points{point};
  cv::cornerSubPix(grey, points, cv::Size(half_window_px, half_window_px), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
  point = points[0];
}

cv::Ptr<cv::aruco::Dictionary> DictionaryOfFamily(const std::string& family) {
  if (family == "tag36h11") return cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11);
  if (family == "tag36h10") return cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h10);
  if (family == "tag25h9") return cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_25h9);
  if (family == "tag16h5") return cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_16h5);
  throw core::Error("Kalibr AprilGrid: OpenCV has no dictionary of the family '" + family + "'");
}

}  // namespace aruco_detail

std::vector<DetectedCorner> DetectKalibrAprilGridCorners(const cv::Mat& grey8, const core::CalibrationBoard& board,
                                                         const BoardDetectorOptions& options) {
  using namespace aruco_detail;
  const cv::Ptr<cv::aruco::Dictionary> dictionary = DictionaryOfFamily(board.tag_family);
  // Kalibr's tags have a 2-module border.
  const Markers markers = DetectMarkers(grey8, dictionary, 2);
  const int first_id = board.first_tag_id;
  const int tag_count = board.rows * board.cols;
  // One detection per id: the largest, should a tag be found twice.
  std::map<int, std::size_t> by_id;
  for (std::size_t i = 0; i < markers.ids.size(); ++i) {
    const int id = markers.ids[i];
    if (id < first_id || id >= first_id + tag_count) continue;  // not this board's
    const auto [at, inserted] = by_id.emplace(id, i);
    if (!inserted && SideLength_px(markers.corners[i]) > SideLength_px(markers.corners[at->second])) at->second = i;
  }
  const core::AprilTagFamilyLayout* layout = core::FindAprilTagFamily(board.tag_family);
  const int modules = layout->width_at_border + 2;
  // OpenCV reads these families' bit images mirrored against libapriltag's:
  // its corner k is the board's (libapriltag's) corner kBoardCorner[k].
  constexpr std::array<int, 4> kBoardCorner = {1, 0, 3, 2};
  std::vector<DetectedCorner> detected;
  for (const auto& [id, i] : by_id) {
    std::vector<cv::Point2f> quad = markers.corners[i];
    if (options.refine_half_window_px > 0) {
      // Each corner is an X-corner where the tag's 2-module border meets a
      // corner square: the window stays within both (less a pixel of blur).
      // OpenCV's contour corners lie up to a few pixels off such a corner,
      // beyond where a small window sees it: a first pass with the largest
      // clean window (at most 12 px), then the options' window.
      const double side_px = SideLength_px(quad);
      const int clean_px =
          static_cast<int>(std::floor(std::min(2.0 * side_px / modules, board.tag_spacing * side_px) - 1.0));
      const int coarse = std::min(clean_px, 12);
      const int fine = std::min(options.refine_half_window_px, clean_px);
      for (cv::Point2f& point : quad) {
        if (coarse > fine) RefineOne(grey8, point, coarse);
        RefineOne(grey8, point, fine);
      }
    }
    const int tag_index = id - first_id;  // r * cols + c: Corners() holds tags in id order
    for (int k = 0; k < 4; ++k) {
      const cv::Point2f& p = quad[static_cast<std::size_t>(k)];
      detected.push_back({4 * tag_index + kBoardCorner[static_cast<std::size_t>(k)], Eigen::Vector2d(p.x, p.y)});
    }
  }
  std::sort(detected.begin(), detected.end(),
            [](const DetectedCorner& a, const DetectedCorner& b) { return a.index < b.index; });
  return detected;
}

std::vector<DetectedCorner> DetectCharucoCorners(const cv::Mat& grey8, const core::CalibrationBoard& board,
                                                 const BoardDetectorOptions& options) {
  using namespace aruco_detail;
  const cv::Ptr<cv::aruco::Dictionary> dictionary =
      cv::aruco::getPredefinedDictionary(static_cast<int>(board.aruco_dictionary));  // core's enum has OpenCV's values
  const Markers markers = DetectMarkers(grey8, dictionary, 1);
  if (markers.ids.empty()) return {};

  // OpenCV 4.6 lays out only opticap's current layout. The legacy layout of
  // an even number of rows is that of one more row with the top row cut
  // off: that row's markers get an id no detection carries, and its corners
  // are dropped.
  const bool legacy = board.legacy_layout && board.rows % 2 == 0;
  const int opencv_rows = legacy ? board.rows + 1 : board.rows;
  const int cut_markers = legacy ? board.cols / 2 : 0;
  const int cut_corners = legacy ? board.cols - 1 : 0;
  const cv::Ptr<cv::aruco::CharucoBoard> opencv =
      cv::aruco::CharucoBoard::create(board.cols, opencv_rows, static_cast<float>(board.tag_size_m),
                                      static_cast<float>(board.marker_size_m), dictionary);
  for (std::size_t k = 0; k < opencv->ids.size(); ++k) {
    const int index = static_cast<int>(k) - cut_markers;
    opencv->ids[k] = index < 0 ? -1 : board.first_tag_id + index;
  }
  std::vector<cv::Point2f> corners;
  std::vector<int> ids;
  cv::aruco::interpolateCornersCharuco(markers.corners, markers.ids, grey8, opencv, corners, ids);

  // OpenCV 4.6's ChArUco corners sit half a pixel right of and below the
  // true ones (docs/detect.md gives the measurement).
  const cv::Point2f kOpenCvBias_px(0.5f, 0.5f);
  const double offset_fraction = 0.5 * (board.tag_size_m - board.marker_size_m) / board.marker_size_m;
  std::vector<DetectedCorner> detected;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const int index = ids[i] - cut_corners;
    if (index < 0) continue;
    cv::Point2f point = corners[i] - kOpenCvBias_px;
    if (options.refine_half_window_px > 0) {
      // The window must stay clear of the markers, which begin
      // (square - marker) / 2 from the corner along both axes: that gap in
      // pixels from the nearest marker's size, less a pixel of blur.
      double nearest = 1e30;
      double side_px = 0.0;
      for (const std::vector<cv::Point2f>& quad : markers.corners) {
        const cv::Point2f centre = 0.25f * (quad[0] + quad[1] + quad[2] + quad[3]);
        const double distance = cv::norm(centre - point);
        if (distance < nearest) {
          nearest = distance;
          side_px = SideLength_px(quad);
        }
      }
      const int half = std::min(options.refine_half_window_px,
                                static_cast<int>(std::floor(offset_fraction * side_px - 1.0)));
      RefineOne(grey8, point, half);
    }
    detected.push_back({index, Eigen::Vector2d(point.x, point.y)});
  }
  std::sort(detected.begin(), detected.end(),
            [](const DetectedCorner& a, const DetectedCorner& b) { return a.index < b.index; });
  return detected;
}

}  // namespace opticap::detect::internal
