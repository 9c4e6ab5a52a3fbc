#pragma once
// What a printed calibration board looks like at a point of its plane
// (internal to synthetic): the reflectance the board renderer samples.
// AprilGrid tags come from libapriltag's own family bits and ChArUco
// markers from OpenCV's dictionaries, so they decode to their ids bit for
// bit.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "opticap/core/calibration_board.h"

namespace opticap::synthetic::internal {

// One tag's modules as printed: total_width x total_width cells, row 0 at
// the top of the tag (towards the board's +y), 1 white and 0 black. Data
// bits are the code's bits (bit i, most significant first, at libapriltag's
// bit_x[i], bit_y[i] from the border's corner); around them the black
// border (inside it, for a reversed border, the white one) as
// apriltag_to_image draws it. Cells that are neither, outside the border,
// are white (paper).
std::vector<std::uint8_t> TagModules(const core::CalibrationBoard& board, int tag_id);
// A tag as Kalibr prints it (board.corner_squares): width_at_border + 2
// cells, all of them inside the detected quad, a 2-cell black border
// around the same data bits.
std::vector<std::uint8_t> KalibrTagModules(const core::CalibrationBoard& board, int tag_id);

// A convex polygon in the board plane (metres), counter-clockwise or
// clockwise, with room for what clipping a quadrilateral by a box leaves.
struct BoardPolygon {
  std::array<Eigen::Vector2d, 16> vertices;
  int count = 0;

  double Area() const;
  // The part inside [x_min, x_max] x [y_min, y_max].
  BoardPolygon ClippedToBox(double x_min, double y_min, double x_max, double y_max) const;
};

class BoardTexture {
 public:
  explicit BoardTexture(const core::CalibrationBoard& board);  // board.Check() must pass

  // Whether (x, y) in the board frame (metres) is on the printed sheet.
  bool OnSheet(double x_m, double y_m) const {
    return x_m >= sheet_min_x_ && x_m < sheet_max_x_ && y_m >= sheet_min_y_ && y_m < sheet_max_y_;
  }
  // 1 for white paper, 0 for black ink at a point on the sheet.
  float Reflectance(double x_m, double y_m) const;

  // Exact areas of a convex polygon's parts: on the sheet, and covered by
  // ink (inside the sheet). The renderer's box filter.
  double SheetArea(const BoardPolygon& polygon) const;
  double InkArea(const BoardPolygon& polygon) const;

 private:
  float AprilGridReflectance(double x_m, double y_m) const;
  float ChessboardReflectance(double x_m, double y_m) const;
  float CharucoReflectance(double x_m, double y_m) const;
  double AprilGridInkArea(const BoardPolygon& polygon, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const;
  double CharucoInkArea(const BoardPolygon& polygon, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const;
  // Kalibr's corner squares: whether a point, given from the lower-left
  // corner of its nearest tag, is on one.
  bool OnCornerSquare(double u_m, double v_m) const;

  core::CalibrationBoard board_;
  double sheet_min_x_ = 0.0, sheet_min_y_ = 0.0, sheet_max_x_ = 0.0, sheet_max_y_ = 0.0;
  double pitch_m_ = 0.0;
  double half_gap_m_ = 0.0;
  double module_m_ = 0.0;
  int width_at_border_ = 0;
  int total_width_ = 0;
  int border_start_ = 0;  // first module of the border within a tag's modules
  std::vector<std::vector<std::uint8_t>> tags_;  // by row * cols + col
  double gap_m_ = 0.0;  // AprilGrid: the gap between tags, the corner squares' edge
  // ChArUco: the marker in each square (by row * cols + col; rows from the
  // bottom), an index into markers_ or -1 for a black square; each marker's
  // cells (ArucoMarkerModules); the marker's offset in its square.
  std::vector<int> square_marker_;
  std::vector<std::vector<std::uint8_t>> markers_;
  int marker_width_ = 0;  // cells along a marker's side
  double marker_m_ = 0.0;
  double marker_offset_m_ = 0.0;
};

}  // namespace opticap::synthetic::internal
