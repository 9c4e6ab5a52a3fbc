#pragma once
// Board corners found through OpenCV's aruco module: AprilGrids as Kalibr
// prints them (2-module borders, corner squares) and ChArUco boards.
// Internal to detect; DetectBoardCorners (board_detector.h) dispatches here.

#include <vector>

#include <opencv2/core.hpp>

#include "opticap/core/calibration_board.h"
#include "opticap/detect/board_detector.h"

namespace opticap::detect::internal {

std::vector<DetectedCorner> DetectKalibrAprilGridCorners(const cv::Mat& grey8, const core::CalibrationBoard& board,
                                                         const BoardDetectorOptions& options);
std::vector<DetectedCorner> DetectCharucoCorners(const cv::Mat& grey8, const core::CalibrationBoard& board,
                                                 const BoardDetectorOptions& options);

}  // namespace opticap::detect::internal
