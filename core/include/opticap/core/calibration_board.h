#pragma once
// A printed calibration board: an AprilGrid (a grid of AprilTags, as Kalibr
// prints them) or a chessboard. The description is shared by the synthetic
// renderer, the detector and the calibration; docs/synthetic.md
// shows the layout.
//
// Board frame (right-handed, metres), seen from the printed side:
//   origin  the lower-left corner of the pattern: the outer corner of the
//           black border of the lower-left tag (AprilGrid), or the outer
//           corner of the lower-left square (chessboard);
//   x       to the right, along the columns;
//   y       up, along the rows;
//   z       out of the printed face, towards whoever looks at it. A camera
//           sees the printed side when its centre has z > 0 in this frame.
// The printed sheet adds a white margin (Margin_m) around the pattern, so it
// spans [-Margin_m, Extent_m - Margin_m] in x and y.
//
// AprilGrid: the tag in row r (from the bottom) and column c (from the left)
// has id first_tag_id + r * cols + c and is printed upright (the top of the
// tag towards +y). Its corners are numbered as libapriltag numbers a
// detection's det->p[0..3]: 0 lower left, 1 lower right, 2 upper right,
// 3 upper left, counter-clockwise about +z. The gaps between tags are white.
//
// Chessboard: rows x cols squares; the lower-left square is black. Its inner
// corners, (rows - 1) x (cols - 1) of them, are numbered row by row from the
// lower left: corner j * (cols - 1) + i sits at ((i + 1) s, (j + 1) s, 0).

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace opticap::core {

enum class BoardKind { kAprilGrid, kChessboard };

// "aprilgrid" or "chessboard", as board files spell them.
std::string_view BoardKindName(BoardKind kind);
std::optional<BoardKind> ParseBoardKind(std::string_view name);

// The printed layout of a libapriltag family, in modules (the tag's bit
// cells): the detected quad (the black border's outer edge, or for families
// with a reversed border the white border's outer edge) is width_at_border
// modules wide; the whole tag, data bits outside a reversed border included,
// total_width.
struct AprilTagFamilyLayout {
  std::string_view name;  // libapriltag's family name, e.g. "tag36h11"
  int code_count = 0;     // ids 0 .. code_count - 1
  int width_at_border = 0;
  int total_width = 0;
  bool reversed_border = false;
};

// The families libapriltag 3 ships; nullptr for any other name.
const AprilTagFamilyLayout* FindAprilTagFamily(std::string_view name);
const std::vector<AprilTagFamilyLayout>& AprilTagFamilies();

// One point of the board that a detector reports.
struct BoardCorner {
  int tag_id = -1;  // AprilGrid: the tag's id; chessboard: -1
  int corner = 0;   // AprilGrid: 0..3 (see above); chessboard: inner-corner index
  Eigen::Vector3d p_in_board = Eigen::Vector3d::Zero();
};

struct CalibrationBoard {
  BoardKind kind = BoardKind::kAprilGrid;
  std::string tag_family = "tag36h11";  // AprilGrid only: a libapriltag family name
  int rows = 6, cols = 8;               // tags (AprilGrid) or squares (chessboard)
  // AprilGrid: edge of a tag's detected quad (for the classic families the
  // black border's outer edge); chessboard: edge of a square.
  double tag_size_m = 0.08;
  // AprilGrid only: the white gap between neighbouring tags as a fraction of
  // tag_size_m (Kalibr's tagSpacing).
  double tag_spacing = 0.25;
  int first_tag_id = 0;  // AprilGrid only

  // Throws Error naming the first field out of range: rows or cols below 1
  // (AprilGrid) or 2 (chessboard); a size or spacing not positive and
  // finite; an unknown family; ids beyond the family's codes; a spacing too
  // small for a reversed-border family's outer data bits.
  void Check() const;

  // Every detectable point in the board frame. AprilGrid: tags in id order,
  // each with corners 0..3; chessboard: inner corners in index order.
  std::vector<BoardCorner> Corners() const;
  int CornerCount() const;

  // AprilGrid: the edge of one tag module (tag_size_m / width_at_border).
  double ModuleSize_m() const;
  // Distance from one tag's origin corner to the next tag's, along x or y
  // (AprilGrid: tag_size_m (1 + tag_spacing)); chessboard: the square size.
  double Pitch_m() const;
  // The white margin printed around the pattern. AprilGrid: one gap
  // (tag_spacing * tag_size_m) but no less than the tag's own outer ring plus
  // one module, (total_width - width_at_border) / 2 + 1 modules; chessboard:
  // one square.
  double Margin_m() const;
  // Printed size including the margin, x then y.
  Eigen::Vector2d Extent_m() const;
  // Lower-left and upper-right corners of the printed sheet in the board
  // frame (z = 0).
  Eigen::Vector2d SheetMin_m() const;
  Eigen::Vector2d SheetMax_m() const;

  friend bool operator==(const CalibrationBoard&, const CalibrationBoard&) = default;
};

}  // namespace opticap::core
