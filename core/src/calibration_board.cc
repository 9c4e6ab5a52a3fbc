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
  }
  return "aprilgrid";
}

std::optional<BoardKind> ParseBoardKind(std::string_view name) {
  if (name == "aprilgrid") return BoardKind::kAprilGrid;
  if (name == "chessboard") return BoardKind::kChessboard;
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
  const int min_count = kind == BoardKind::kChessboard ? 2 : 1;
  if (rows < min_count) throw Error("board rows: " + std::to_string(rows) + " is below " + std::to_string(min_count));
  if (cols < min_count) throw Error("board cols: " + std::to_string(cols) + " is below " + std::to_string(min_count));
  if (!PositiveFinite(tag_size_m)) throw Error("board tag_size_m: " + Number(tag_size_m) + " is not a positive size");
  if (kind == BoardKind::kChessboard) return;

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
  if (first_tag_id < 0) throw Error("board first_tag_id: " + std::to_string(first_tag_id) + " is negative");
  const long long last_id = static_cast<long long>(first_tag_id) + static_cast<long long>(rows) * cols - 1;
  if (last_id >= family.code_count) {
    throw Error("board first_tag_id: tags " + std::to_string(first_tag_id) + ".." + std::to_string(last_id) +
                " exceed the " + std::to_string(family.code_count) + " codes of " + std::string(family.name));
  }
}

int CalibrationBoard::CornerCount() const {
  if (kind == BoardKind::kChessboard) return (rows - 1) * (cols - 1);
  return 4 * rows * cols;
}

std::vector<BoardCorner> CalibrationBoard::Corners() const {
  std::vector<BoardCorner> corners;
  corners.reserve(static_cast<std::size_t>(std::max(0, CornerCount())));
  const double s = tag_size_m;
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
  return tag_size_m / Family(*this).width_at_border;
}

double CalibrationBoard::Pitch_m() const {
  if (kind == BoardKind::kChessboard) return tag_size_m;
  return tag_size_m * (1.0 + tag_spacing);
}

double CalibrationBoard::Margin_m() const {
  if (kind == BoardKind::kChessboard) return tag_size_m;
  const AprilTagFamilyLayout& family = Family(*this);
  const double min_modules = 0.5 * (family.total_width - family.width_at_border) + 1.0;
  return std::max(tag_spacing * tag_size_m, min_modules * ModuleSize_m());
}

Eigen::Vector2d CalibrationBoard::Extent_m() const {
  const double margin = Margin_m();
  if (kind == BoardKind::kChessboard) {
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
