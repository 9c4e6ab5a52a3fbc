#pragma once
// What one camera saw of a calibration board in one image: the board's
// corners it found, each with its place on the board and its pixel. The
// input of the intrinsic and board-extrinsic calibrations, whatever found
// the corners (detect/board_detector.h on images, or a file of corners).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace opticap::calib {

struct BoardView {
  // The capture instant: images with the same frame in different cameras
  // were taken at the same time (the board at one pose).
  std::int64_t frame = 0;
  // Where the view came from (an image path, a record of a recording), for
  // messages.
  std::string source;
  // Parallel arrays, one entry per corner found: the corner's index in
  // core::CalibrationBoard::Corners(), its place in the board frame
  // (metres, z = 0) and its pixel (OpenCV's convention: the centre of the
  // top-left pixel is (0, 0)).
  std::vector<int> corner_index;
  std::vector<Eigen::Vector3d> p_in_board;
  std::vector<Eigen::Vector2d> position_px;

  int CornerCount() const { return static_cast<int>(position_px.size()); }
};

}  // namespace opticap::calib
