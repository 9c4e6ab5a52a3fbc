#include "opticap/core/calibration_board.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "opticap/core/error.h"

namespace opticap::core {
namespace {

std::string Number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", value);
  return text;
}

bool PositiveFinite(double value) { return std::isfinite(value) && value > 0.0; }

const AprilTagFamilyLayout& Family(const CalibrationBoard& board) {
  const AprilTagFamilyLayout* family = FindAprilTagFamily(board.tag_family);
  if (family == nullptr) throw Error("board tag_family: unknown AprilTag family '" + board.tag_family + "'");
  return *family;
}

}  // namespace

std::string_view BoardKindName(BoardKind kind) {
  switch (kind) {
    case BoardKind::kAprilGrid:
      return "aprilgrid";
    case BoardKind::kChessboard:
      return "chessboard";
    case BoardKind::kCharuco:
      return "charuco";
  }
  return "aprilgrid";
}

std::optional<BoardKind> ParseBoardKind(std::string_view name) {
  if (name == "aprilgrid") return BoardKind::kAprilGrid;
  if (name == "chessboard") return BoardKind::kChessboard;
  if (name == "charuco") return BoardKind::kCharuco;
  return std::nullopt;
}

const std::vector<ArucoDictionaryLayout>& ArucoDictionaries() {
  // As OpenCV 4.6 defines them (markerSize, bytesList.rows); a test in
  // detect checks them against cv::aruco::getPredefinedDictionary.
  using D = ArucoDictionary;
  static const std::vector<ArucoDictionaryLayout> dictionaries = {
      {D::k4x4_50, "DICT_4X4_50", 4, 50},       {D::k4x4_100, "DICT_4X4_100", 4, 100},
      {D::k4x4_250, "DICT_4X4_250", 4, 250},    {D::k4x4_1000, "DICT_4X4_1000", 4, 1000},
      {D::k5x5_50, "DICT_5X5_50", 5, 50},       {D::k5x5_100, "DICT_5X5_100", 5, 100},
      {D::k5x5_250, "DICT_5X5_250", 5, 250},    {D::k5x5_1000, "DICT_5X5_1000", 5, 1000},
      {D::k6x6_50, "DICT_6X6_50", 6, 50},       {D::k6x6_100, "DICT_6X6_100", 6, 100},
      {D::k6x6_250, "DICT_6X6_250", 6, 250},    {D::k6x6_1000, "DICT_6X6_1000", 6, 1000},
      {D::k7x7_50, "DICT_7X7_50", 7, 50},       {D::k7x7_100, "DICT_7X7_100", 7, 100},
      {D::k7x7_250, "DICT_7X7_250", 7, 250},    {D::k7x7_1000, "DICT_7X7_1000", 7, 1000},
      // 5x5 bits, whatever OpenCV's header comment says.
      {D::kArucoOriginal, "DICT_ARUCO_ORIGINAL", 5, 1024},
      {D::kAprilTag16h5, "DICT_APRILTAG_16h5", 4, 30},
      {D::kAprilTag25h9, "DICT_APRILTAG_25h9", 5, 35},
      {D::kAprilTag36h10, "DICT_APRILTAG_36h10", 6, 2320},
      {D::kAprilTag36h11, "DICT_APRILTAG_36h11", 6, 587},
  };
  return dictionaries;
}

const ArucoDictionaryLayout& ArucoDictionaryInfo(ArucoDictionary dictionary) {
  const auto index = static_cast<std::size_t>(dictionary);
  if (index >= ArucoDictionaries().size()) throw Error("unknown ArUco dictionary " + std::to_string(index));
  return ArucoDictionaries()[index];
}

std::string_view ArucoDictionaryName(ArucoDictionary dictionary) { return ArucoDictionaryInfo(dictionary).name; }

std::optional<ArucoDictionary> ParseArucoDictionary(std::string_view name) {
  for (const ArucoDictionaryLayout& layout : ArucoDictionaries()) {
    if (layout.name == name) return layout.dictionary;
  }
  return std::nullopt;
}

const std::vector<AprilTagFamilyLayout>& AprilTagFamilies() {
  // As libapriltag 3.3 declares them (ncodes, width_at_border, total_width,
  // reversed_border); a test checks them against the library's structs.
  static const std::vector<AprilTagFamilyLayout> families = {
      {"tag36h11", 587, 8, 10, false},         {"tag36h10", 2320, 8, 10, false},
      {"tag25h9", 35, 7, 9, false},            {"tag16h5", 30, 6, 8, false},
      {"tagStandard41h12", 2115, 5, 9, true},  {"tagStandard52h13", 48714, 6, 10, true},
      {"tagCircle21h7", 38, 5, 9, true},       {"tagCircle49h12", 65535, 5, 11, true},
      {"tagCustom48h12", 42211, 6, 10, true},
  };
  return families;
}

const AprilTagFamilyLayout* FindAprilTagFamily(std::string_view name) {
  for (const AprilTagFamilyLayout& family : AprilTagFamilies()) {
    if (family.name == name) return &family;
  }
  return nullptr;
}

void CalibrationBoard::Check() const {
  const int min_count = kind == BoardKind::kAprilGrid ? 1 : 2;
  if (rows < min_count) throw Error("board rows: " + std::to_string(rows) + " is below " + std::to_string(min_count));
  if (cols < min_count) throw Error("board cols: " + std::to_string(cols) + " is below " + std::to_string(min_count));
  if (!PositiveFinite(tag_size_m)) throw Error("board tag_size_m: " + Number(tag_size_m) + " is not a positive size");
  if (kind == BoardKind::kChessboard) return;
  if (kind == BoardKind::kCharuco) {
    if (!PositiveFinite(marker_size_m) || !(marker_size_m < tag_size_m)) {
      throw Error("board marker_size_m: " + Number(marker_size_m) + " is not a positive size below tag_size_m " +
                  Number(tag_size_m));
    }
    const ArucoDictionaryLayout* dictionary = nullptr;
    for (const ArucoDictionaryLayout& layout : ArucoDictionaries()) {
      if (layout.dictionary == aruco_dictionary) dictionary = &layout;
    }
    if (dictionary == nullptr) throw Error("board aruco_dictionary: unknown dictionary");
    if (first_tag_id < 0) throw Error("board first_tag_id: " + std::to_string(first_tag_id) + " is negative");
    const long long last_id = static_cast<long long>(first_tag_id) + CharucoMarkerCount() - 1;
    if (last_id >= dictionary->code_count) {
      throw Error("board first_tag_id: markers " + std::to_string(first_tag_id) + ".." + std::to_string(last_id) +
                  " exceed the " + std::to_string(dictionary->code_count) + " codes of " +
                  std::string(dictionary->name));
    }
    return;
  }

  const AprilTagFamilyLayout& family = Family(*this);
  if (!PositiveFinite(tag_spacing)) {
    throw Error("board tag_spacing: " + Number(tag_spacing) + " is not a positive fraction");
  }
  if (family.reversed_border) {
    // The data bits outside a reversed border must not run into the
    // neighbouring tag's.
    const double min_spacing =
        static_cast<double>(family.total_width - family.width_at_border) / family.width_at_border;
    if (tag_spacing < min_spacing) {
      throw Error("board tag_spacing: " + Number(tag_spacing) + " is below " + Number(min_spacing) + ", the least " +
                  std::string(family.name) + " needs for its outer data bits");
    }
  }
  if (corner_squares && family.reversed_border) {
    throw Error("board corner_squares: " + std::string(family.name) +
                " has a reversed border; Kalibr's corner squares need a classic one");
  }
  if (first_tag_id < 0) throw Error("board first_tag_id: " + std::to_string(first_tag_id) + " is negative");
  const long long last_id = static_cast<long long>(first_tag_id) + static_cast<long long>(rows) * cols - 1;
  if (last_id >= family.code_count) {
    throw Error("board first_tag_id: tags " + std::to_string(first_tag_id) + ".." + std::to_string(last_id) +
                " exceed the " + std::to_string(family.code_count) + " codes of " + std::string(family.name));
  }
}

int CalibrationBoard::CornerCount() const {
  if (kind != BoardKind::kAprilGrid) return (rows - 1) * (cols - 1);
  return 4 * rows * cols;
}

int CalibrationBoard::CharucoMarkerCount() const { return rows * cols / 2; }

int CalibrationBoard::CharucoMarkerId(int col, int row) const {
  if (col < 0 || row < 0 || col >= cols || row >= rows) return -1;
  const int row_from_top = rows - 1 - row;
  // The legacy layout of an even number of rows puts markers on the other
  // colour of squares.
  const int marker_parity = legacy_layout && rows % 2 == 0 ? 0 : 1;
  if ((col + row_from_top) % 2 != marker_parity) return -1;
  // Markers in the rows above: a row that starts with a marker (q of the
  // marker parity) holds (cols + 1) / 2 of them, any other cols / 2.
  int before = 0;
  for (int q = 0; q < row_from_top; ++q) before += (q % 2 == marker_parity) ? (cols + 1) / 2 : cols / 2;
  // This row's markers are at the columns c with c + q of the marker parity.
  const int first_col = (row_from_top % 2 == marker_parity) ? 0 : 1;
  return first_tag_id + before + (col - first_col) / 2;
}

std::vector<BoardCorner> CalibrationBoard::Corners() const {
  std::vector<BoardCorner> corners;
  corners.reserve(static_cast<std::size_t>(std::max(0, CornerCount())));
  const double s = tag_size_m;
  if (kind == BoardKind::kCharuco) {
    // OpenCV's corner (i, j), at ((i + 1) s, (j + 1) s) in its y-down frame.
    for (int j = 0; j + 1 < rows; ++j) {
      for (int i = 0; i + 1 < cols; ++i) {
        corners.push_back({-1, j * (cols - 1) + i, Eigen::Vector3d((i + 1) * s, (rows - 1 - j) * s, 0.0)});
      }
    }
    return corners;
  }
  if (kind == BoardKind::kChessboard) {
    for (int j = 0; j + 1 < rows; ++j) {
      for (int i = 0; i + 1 < cols; ++i) {
        corners.push_back({-1, j * (cols - 1) + i, Eigen::Vector3d((i + 1) * s, (j + 1) * s, 0.0)});
      }
    }
    return corners;
  }
  const double pitch = Pitch_m();
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const int id = first_tag_id + r * cols + c;
      const double x0 = c * pitch;
      const double y0 = r * pitch;
      corners.push_back({id, 0, Eigen::Vector3d(x0, y0, 0.0)});
      corners.push_back({id, 1, Eigen::Vector3d(x0 + s, y0, 0.0)});
      corners.push_back({id, 2, Eigen::Vector3d(x0 + s, y0 + s, 0.0)});
      corners.push_back({id, 3, Eigen::Vector3d(x0, y0 + s, 0.0)});
    }
  }
  return corners;
}

double CalibrationBoard::ModuleSize_m() const {
  if (kind == BoardKind::kChessboard) return tag_size_m;
  if (kind == BoardKind::kCharuco) return marker_size_m / (ArucoDictionaryInfo(aruco_dictionary).marker_bits + 2);
  return tag_size_m / (Family(*this).width_at_border + (corner_squares ? 2 : 0));
}

double CalibrationBoard::Pitch_m() const {
  if (kind != BoardKind::kAprilGrid) return tag_size_m;
  return tag_size_m * (1.0 + tag_spacing);
}

double CalibrationBoard::Margin_m() const {
  if (kind != BoardKind::kAprilGrid) return tag_size_m;
  if (corner_squares) return 2.0 * tag_spacing * tag_size_m;
  const AprilTagFamilyLayout& family = Family(*this);
  const double min_modules = 0.5 * (family.total_width - family.width_at_border) + 1.0;
  return std::max(tag_spacing * tag_size_m, min_modules * ModuleSize_m());
}

Eigen::Vector2d CalibrationBoard::Extent_m() const {
  const double margin = Margin_m();
  if (kind != BoardKind::kAprilGrid) {
    return {cols * tag_size_m + 2.0 * margin, rows * tag_size_m + 2.0 * margin};
  }
  const double gap = tag_spacing * tag_size_m;
  return {cols * tag_size_m + (cols - 1) * gap + 2.0 * margin, rows * tag_size_m + (rows - 1) * gap + 2.0 * margin};
}

Eigen::Vector2d CalibrationBoard::SheetMin_m() const {
  const double margin = Margin_m();
  return {-margin, -margin};
}

Eigen::Vector2d CalibrationBoard::SheetMax_m() const { return SheetMin_m() + Extent_m(); }

}  // namespace opticap::core
