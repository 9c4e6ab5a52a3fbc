#pragma once
// A printed calibration board: an AprilGrid (a grid of AprilTags, as opticap
// or Kalibr prints them), a chessboard or a ChArUco board. The description
// is shared by the synthetic renderer, the detector and the calibration;
// docs/synthetic.md shows the layout.
//
// Board frame (right-handed, metres), seen from the printed side:
//   origin  the lower-left corner of the pattern: the outer corner of the
//           black border of the lower-left tag (AprilGrid), or the outer
//           corner of the lower-left square (chessboard, ChArUco);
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
// With corner_squares (Kalibr's print), each tag instead has a 2-module
// black border (tag_size_m spans width_at_border + 2 modules) and a black
// square of the gap's size sits at each of its corners, touching it, so
// that every tag corner is an X-corner; the corners are the same points.
//
// Chessboard: rows x cols squares; the lower-left square is black. Its inner
// corners, (rows - 1) x (cols - 1) of them, are numbered row by row from the
// lower left: corner j * (cols - 1) + i sits at ((i + 1) s, (j + 1) s, 0).
//
// ChArUco: as OpenCV's cv::aruco::CharucoBoard (4.6 and later) lays it out.
// OpenCV's board frame has its origin at the upper-left corner of the
// pattern, x right and y down (its z into the printed face); a point there
// is (x, y_cv) here at (x, rows s - y_cv), z negated. Counting squares
// from the top (q = rows - 1 - r for the square in row r from the bottom)
// and from the left (c): the upper-left square is black, and a square
// holds a marker when c + q is odd. The markers carry ids first_tag_id,
// first_tag_id + 1, ... row by row from the top, left to right, each
// printed upright (the top of its bit image towards +y), marker_size_m wide
// (its black border's outer edge, one bit wide) and centred in its square.
// The inner corners are numbered as OpenCV numbers ChArUco corners, row by
// row from the top left: corner j * (cols - 1) + i sits at
// ((i + 1) s, (rows - 1 - j) s, 0).
// legacy_layout: the squares and markers of OpenCV up to 4.5 (the "legacy
// pattern" of OpenCV 4.7's setLegacyPattern); they differ only for an even
// number of rows: there the upper-left square is white and holds the first
// marker (markers where c + q is even). Marker ids and corner numbers still
// run from the top left as above (OpenCV up to 4.5 numbered corners from
// the lower left). For odd rows both layouts are the same board.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace opticap::core {

enum class BoardKind { kAprilGrid, kChessboard, kCharuco };

// "aprilgrid", "chessboard" or "charuco", as board files spell them.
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

// OpenCV's predefined ArUco dictionaries, in the order (and with the values)
// of cv::aruco::PREDEFINED_DICTIONARY_NAME.
enum class ArucoDictionary {
  k4x4_50, k4x4_100, k4x4_250, k4x4_1000,
  k5x5_50, k5x5_100, k5x5_250, k5x5_1000,
  k6x6_50, k6x6_100, k6x6_250, k6x6_1000,
  k7x7_50, k7x7_100, k7x7_250, k7x7_1000,
  kArucoOriginal,
  kAprilTag16h5, kAprilTag25h9, kAprilTag36h10, kAprilTag36h11,
};

struct ArucoDictionaryLayout {
  ArucoDictionary dictionary = ArucoDictionary::k4x4_50;
  std::string_view name;  // OpenCV's name, e.g. "DICT_4X4_50"
  int marker_bits = 0;    // data bits along a side (inside a one-bit border)
  int code_count = 0;     // ids 0 .. code_count - 1
};

// All of them, in enum order (a test checks them against OpenCV's).
const std::vector<ArucoDictionaryLayout>& ArucoDictionaries();
const ArucoDictionaryLayout& ArucoDictionaryInfo(ArucoDictionary dictionary);
std::string_view ArucoDictionaryName(ArucoDictionary dictionary);
// By OpenCV's name ("DICT_6X6_250", "DICT_APRILTAG_36h11"); nullopt otherwise.
std::optional<ArucoDictionary> ParseArucoDictionary(std::string_view name);

// One point of the board that a detector reports.
struct BoardCorner {
  int tag_id = -1;  // AprilGrid: the tag's id; chessboard, ChArUco: -1
  int corner = 0;   // AprilGrid: 0..3 (see above); otherwise the inner-corner index
  Eigen::Vector3d p_in_board = Eigen::Vector3d::Zero();
};

struct CalibrationBoard {
  BoardKind kind = BoardKind::kAprilGrid;
  std::string tag_family = "tag36h11";  // AprilGrid only: a libapriltag family name
  // Tags (AprilGrid) or squares (chessboard, ChArUco).
  int rows = 6, cols = 8;
  // AprilGrid: edge of a tag's detected quad (for the classic families the
  // black border's outer edge); chessboard, ChArUco: edge of a square.
  double tag_size_m = 0.08;
  // AprilGrid only: the white gap between neighbouring tags as a fraction of
  // tag_size_m (Kalibr's tagSpacing).
  double tag_spacing = 0.25;
  // AprilGrid: the lower-left tag's id; ChArUco: the first marker's id.
  int first_tag_id = 0;
  // AprilGrid only: printed as Kalibr prints it (see above).
  bool corner_squares = false;
  // ChArUco only: the markers' dictionary, their edge (the black border's
  // outer edge, below tag_size_m) and the layout (see above).
  ArucoDictionary aruco_dictionary = ArucoDictionary::k4x4_50;
  double marker_size_m = 0.06;
  bool legacy_layout = false;

  // Throws Error naming the first field out of range: rows or cols below 1
  // (AprilGrid) or 2 (chessboard, ChArUco); a size or spacing not positive
  // and finite; an unknown family; ids beyond the family's (dictionary's)
  // codes; a spacing too small for a reversed-border family's outer data
  // bits; corner squares on a reversed-border family; a marker not smaller
  // than its square.
  void Check() const;

  // Every detectable point in the board frame. AprilGrid: tags in id order,
  // each with corners 0..3; chessboard, ChArUco: inner corners in index
  // order.
  std::vector<BoardCorner> Corners() const;
  int CornerCount() const;

  // ChArUco: the number of markers (rows * cols / 2, rounded down), and the
  // id of the marker in the square of column `col` from the left and row
  // `row` from the bottom, or -1 for a black square.
  int CharucoMarkerCount() const;
  int CharucoMarkerId(int col, int row) const;

  // AprilGrid: the edge of one tag module (tag_size_m / width_at_border, or
  // with corner squares tag_size_m / (width_at_border + 2)); ChArUco: of
  // one marker bit (marker_size_m / (marker_bits + 2)); chessboard: the
  // square size.
  double ModuleSize_m() const;
  // Distance from one tag's origin corner to the next tag's, along x or y
  // (AprilGrid: tag_size_m (1 + tag_spacing)); chessboard, ChArUco: the
  // square size.
  double Pitch_m() const;
  // The white margin printed around the pattern. AprilGrid: one gap
  // (tag_spacing * tag_size_m) but no less than the tag's own outer ring plus
  // one module, (total_width - width_at_border) / 2 + 1 modules; with
  // corner squares, two gaps (the outer squares fill the first);
  // chessboard, ChArUco: one square.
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
