#pragma once
// The corners of a calibration board in one image: AprilGrids (opticap's
// and Kalibr's prints), chessboards and ChArUco boards
// (core/calibration_board.h gives each layout and how its corners are
// numbered). docs/detect.md describes the methods and their measured
// accuracy on rendered boards.
//
// Every corner found is reported, each once, with its index in
// board.Corners(); where the detector allows it (AprilGrid, ChArUco), a
// partial board gives the corners it shows. Pixels follow OpenCV's
// convention (the centre of the top-left pixel is (0, 0)), whatever
// convention the underlying detector has.

#include <vector>

#include <Eigen/Core>

#include "opticap/core/calibration_board.h"
#include "opticap/core/image.h"

namespace opticap::detect {

struct BoardDetectorOptions {
  // AprilGrid (opticap's print, through libapriltag): move each tag's
  // corners to the intersections of straight lines fitted to its four
  // border edges to a fraction of a pixel; false keeps libapriltag's own
  // corners, less accurate (docs/detect.md).
  bool refine_tag_edges = true;
  // Chessboard: cv::cornerSubPix on OpenCV's corners in a window of this
  // half-size, capped at 0.45 of the smallest square's side in the image
  // (pixels; 0: OpenCV's corners unrefined).
  int chessboard_half_window_px = 11;
  // Kalibr AprilGrids and ChArUco boards (through OpenCV aruco): the
  // cv::cornerSubPix half-window for their X-corners (pixels; 0: none).
  int refine_half_window_px = 4;
  // libapriltag's quad_decimate (1: full resolution; 2 is quicker on large
  // images and still finds tags of 20 px and more).
  double apriltag_decimate = 1.0;

  // Throws core::Error naming the first option out of range.
  void Check() const;
};

struct DetectedCorner {
  int index = -1;  // into board.Corners()
  Eigen::Vector2d position_px = Eigen::Vector2d::Zero();
};

// The board's corners found in a Mono8 or Mono16 image, in index order. An
// image that shows no board gives none. Mono16 images are scaled so that
// their brightest pixel becomes 255 before the 8-bit detectors see them.
//
// AprilGrid: every tag of the board's family and id range that libapriltag
// decodes gives its four corners (tag id and corner k as
// core/calibration_board.h numbers them), so a board partly outside the
// image or partly hidden gives the corners of the tags it shows (a tag with
// a corner less than 3 px inside the image is left out: libapriltag may
// decode it with its cut corners made up). Ids outside the board are
// ignored; an id found twice counts once (the detection with the larger
// decision margin). When libapriltag finds no tag at all, and for boards
// with corner_squares, the grid is looked for as Kalibr prints it (OpenCV
// aruco, as ChArUco boards are).
//
// Chessboard: OpenCV's findChessboardCorners with (cols - 1, rows - 1)
// inner corners, so only a board seen whole is found (all corners or none).
// OpenCV's order is mapped onto the board's indices from what the image
// shows: the numbering must see the printed side (x to the right of y) and
// put black squares where the board has them (lower-left square black), by
// the grey level at the centre of every square. That decides a turned board
// whenever rows + cols is odd (one inner dimension even, the other odd).
// When rows + cols is even the pattern turned by 180° looks the same, and
// the numbering whose +y axis points more upwards in the image is taken:
// right for a board held less than 90° from upright, 180° off otherwise
// (harmless for one camera's intrinsics, wrong for views shared between
// cameras: use a board with rows + cols odd there). A square board with an
// odd number of squares a side also looks the same turned by 90°: its +y is
// then taken within 45° of the image's up.
//
// Throws core::Error when the options or the board fail their Check, the
// image is empty, or a chessboard has fewer than 4 squares a side (OpenCV
// needs 3 inner corners each way).
std::vector<DetectedCorner> DetectBoardCorners(const core::Image& image, const core::CalibrationBoard& board,
                                               const BoardDetectorOptions& options = {});

}  // namespace opticap::detect
