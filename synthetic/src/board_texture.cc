#include "board_texture.h"

#include <algorithm>
#include <cmath>

#include "apriltag_family.h"
#include "aruco_marker_bits.h"

namespace opticap::synthetic::internal {
namespace {

void FillSquare(std::vector<std::uint8_t>& modules, int width, int first, int size, std::uint8_t value) {
  for (int y = first; y < first + size; ++y) {
    for (int x = first; x < first + size; ++x) modules[static_cast<std::size_t>(y * width + x)] = value;
  }
}

// The part of `polygon` on the side of the line coordinate `axis` = `bound`
// where the coordinate is >= bound (keep_above) or <= bound.
BoardPolygon ClipByLine(const BoardPolygon& polygon, int axis, double bound, bool keep_above) {
  BoardPolygon clipped;
  auto inside = [&](const Eigen::Vector2d& p) { return keep_above ? p[axis] >= bound : p[axis] <= bound; };
  for (int i = 0; i < polygon.count; ++i) {
    const Eigen::Vector2d& a = polygon.vertices[static_cast<std::size_t>(i)];
    const Eigen::Vector2d& b = polygon.vertices[static_cast<std::size_t>((i + 1) % polygon.count)];
    const bool a_inside = inside(a);
    const bool b_inside = inside(b);
    if (a_inside) clipped.vertices[static_cast<std::size_t>(clipped.count++)] = a;
    if (a_inside != b_inside) {
      const double t = (bound - a[axis]) / (b[axis] - a[axis]);
      clipped.vertices[static_cast<std::size_t>(clipped.count++)] = a + t * (b - a);
    }
  }
  return clipped;
}

}  // namespace

double BoardPolygon::Area() const {
  double twice_area = 0.0;
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector2d& a = vertices[static_cast<std::size_t>(i)];
    const Eigen::Vector2d& b = vertices[static_cast<std::size_t>((i + 1) % count)];
    twice_area += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * std::abs(twice_area);
}

BoardPolygon BoardPolygon::ClippedToBox(double x_min, double y_min, double x_max, double y_max) const {
  BoardPolygon clipped = ClipByLine(*this, 0, x_min, true);
  if (clipped.count > 0) clipped = ClipByLine(clipped, 0, x_max, false);
  if (clipped.count > 0) clipped = ClipByLine(clipped, 1, y_min, true);
  if (clipped.count > 0) clipped = ClipByLine(clipped, 1, y_max, false);
  return clipped;
}

std::vector<std::uint8_t> TagModules(const core::CalibrationBoard& board, int tag_id) {
  const AprilTagFamilyPtr family = CreateAprilTagFamily(board.tag_family);
  const int total = family->total_width;
  const int border = family->width_at_border;
  const int start = (total - border) / 2;
  std::vector<std::uint8_t> modules(static_cast<std::size_t>(total * total), 1);
  if (family->reversed_border) {
    // A black ring around a white one; the data bits lie inside the white
    // ring and outside the black one.
    FillSquare(modules, total, start - 1, border + 2, 0);
    FillSquare(modules, total, start, border, 1);
    FillSquare(modules, total, start + 1, border - 2, 0);
  } else {
    FillSquare(modules, total, start, border, 0);
  }
  const std::uint64_t code = family->codes[tag_id];
  const int bits = static_cast<int>(family->nbits);
  for (int i = 0; i < bits; ++i) {
    // bit_x, bit_y count from the border's corner and may be negative (stored
    // unsigned) for bits outside a reversed border.
    const int x = static_cast<int>(static_cast<std::int32_t>(family->bit_x[i])) + start;
    const int y = static_cast<int>(static_cast<std::int32_t>(family->bit_y[i])) + start;
    const bool white = ((code >> (bits - 1 - i)) & 1u) != 0;
    modules[static_cast<std::size_t>(y * total + x)] = white ? 1 : 0;
  }
  return modules;
}

std::vector<std::uint8_t> KalibrTagModules(const core::CalibrationBoard& board, int tag_id) {
  const AprilTagFamilyPtr family = CreateAprilTagFamily(board.tag_family);
  const int width = family->width_at_border + 2;
  std::vector<std::uint8_t> modules(static_cast<std::size_t>(width * width), 0);
  const std::uint64_t code = family->codes[tag_id];
  const int bits = static_cast<int>(family->nbits);
  for (int i = 0; i < bits; ++i) {
    // bit_x, bit_y count from the outer corner of libapriltag's one-cell
    // border; the second border cell moves them in by one.
    const int x = static_cast<int>(family->bit_x[i]) + 1;
    const int y = static_cast<int>(family->bit_y[i]) + 1;
    const bool white = ((code >> (bits - 1 - i)) & 1u) != 0;
    modules[static_cast<std::size_t>(y * width + x)] = white ? 1 : 0;
  }
  return modules;
}

BoardTexture::BoardTexture(const core::CalibrationBoard& board) : board_(board) {
  const Eigen::Vector2d sheet_min = board.SheetMin_m();
  const Eigen::Vector2d sheet_max = board.SheetMax_m();
  sheet_min_x_ = sheet_min.x();
  sheet_min_y_ = sheet_min.y();
  sheet_max_x_ = sheet_max.x();
  sheet_max_y_ = sheet_max.y();
  pitch_m_ = board.Pitch_m();
  if (board.kind == core::BoardKind::kCharuco) {
    marker_width_ = core::ArucoDictionaryInfo(board.aruco_dictionary).marker_bits + 2;
    marker_m_ = board.marker_size_m;
    module_m_ = board.ModuleSize_m();
    marker_offset_m_ = 0.5 * (board.tag_size_m - board.marker_size_m);
    square_marker_.assign(static_cast<std::size_t>(board.rows * board.cols), -1);
    markers_.resize(static_cast<std::size_t>(board.CharucoMarkerCount()));
    for (int row = 0; row < board.rows; ++row) {
      for (int col = 0; col < board.cols; ++col) {
        const int id = board.CharucoMarkerId(col, row);
        if (id < 0) continue;
        const int index = id - board.first_tag_id;
        square_marker_[static_cast<std::size_t>(row * board.cols + col)] = index;
        markers_[static_cast<std::size_t>(index)] = ArucoMarkerModules(board.aruco_dictionary, id);
      }
    }
    return;
  }
  if (board.kind != core::BoardKind::kAprilGrid) return;
  const AprilTagFamilyPtr family = CreateAprilTagFamily(board.tag_family);
  if (board.corner_squares) {
    // Kalibr's tag: every cell inside the detected quad.
    width_at_border_ = family->width_at_border + 2;
    total_width_ = width_at_border_;
  } else {
    width_at_border_ = family->width_at_border;
    total_width_ = family->total_width;
  }
  border_start_ = (total_width_ - width_at_border_) / 2;
  module_m_ = board.ModuleSize_m();
  gap_m_ = board.tag_spacing * board.tag_size_m;
  half_gap_m_ = 0.5 * gap_m_;
  tags_.reserve(static_cast<std::size_t>(board.rows * board.cols));
  for (int i = 0; i < board.rows * board.cols; ++i) {
    tags_.push_back(board.corner_squares ? KalibrTagModules(board, board.first_tag_id + i)
                                         : TagModules(board, board.first_tag_id + i));
  }
}

float BoardTexture::Reflectance(double x_m, double y_m) const {
  switch (board_.kind) {
    case core::BoardKind::kAprilGrid:
      return AprilGridReflectance(x_m, y_m);
    case core::BoardKind::kChessboard:
      return ChessboardReflectance(x_m, y_m);
    case core::BoardKind::kCharuco:
      return CharucoReflectance(x_m, y_m);
  }
  return 1.0f;
}

bool BoardTexture::OnCornerSquare(double u_m, double v_m) const {
  // Around each tag, whose corners' squares span [-gap, 0) and [s, s + gap)
  // along each axis; computed from the nearest tag's corner as the renderer
  // computes its regions (board_rendering.cc), so that both agree to the bit.
  const double s = board_.tag_size_m;
  const bool in_u = (u_m < 0.0 && u_m >= -gap_m_) || (u_m >= s && u_m < s + gap_m_);
  const bool in_v = (v_m < 0.0 && v_m >= -gap_m_) || (v_m >= s && v_m < s + gap_m_);
  return in_u && in_v;
}

float BoardTexture::CharucoReflectance(double x_m, double y_m) const {
  const double col = std::floor(x_m / pitch_m_);
  const double row = std::floor(y_m / pitch_m_);
  if (col < 0.0 || row < 0.0 || col >= board_.cols || row >= board_.rows) return 1.0f;
  const int marker =
      square_marker_[static_cast<std::size_t>(static_cast<int>(row) * board_.cols + static_cast<int>(col))];
  if (marker < 0) return 0.0f;
  const double u = x_m - col * pitch_m_ - marker_offset_m_;
  const double v = y_m - row * pitch_m_ - marker_offset_m_;
  if (u < 0.0 || v < 0.0 || u >= marker_m_ || v >= marker_m_) return 1.0f;
  const int cell_x = std::min(marker_width_ - 1, static_cast<int>(u / module_m_));
  const int cell_y = marker_width_ - 1 - std::min(marker_width_ - 1, static_cast<int>(v / module_m_));  // from the top
  return markers_[static_cast<std::size_t>(marker)][static_cast<std::size_t>(cell_y * marker_width_ + cell_x)];
}

float BoardTexture::AprilGridReflectance(double x_m, double y_m) const {
  // The nearest tag: the boundaries between tags' regions run through the
  // middle of the gaps.
  const int col = std::clamp(static_cast<int>(std::floor((x_m + half_gap_m_) / pitch_m_)), 0, board_.cols - 1);
  const int row = std::clamp(static_cast<int>(std::floor((y_m + half_gap_m_) / pitch_m_)), 0, board_.rows - 1);
  if (board_.corner_squares && OnCornerSquare(x_m - col * pitch_m_, y_m - row * pitch_m_)) return 0.0f;
  const double module_x = std::floor((x_m - col * pitch_m_) / module_m_);
  const double module_y = std::floor((y_m - row * pitch_m_) / module_m_);
  const double column_index = border_start_ + module_x;
  const double row_index = border_start_ + width_at_border_ - 1 - module_y;  // rows from the top
  if (column_index < 0.0 || row_index < 0.0 || column_index >= total_width_ || row_index >= total_width_) return 1.0f;
  const std::vector<std::uint8_t>& modules = tags_[static_cast<std::size_t>(row * board_.cols + col)];
  return modules[static_cast<std::size_t>(row_index) * static_cast<std::size_t>(total_width_) +
                 static_cast<std::size_t>(column_index)];
}

double BoardTexture::SheetArea(const BoardPolygon& polygon) const {
  return polygon.ClippedToBox(sheet_min_x_, sheet_min_y_, sheet_max_x_, sheet_max_y_).Area();
}

double BoardTexture::InkArea(const BoardPolygon& polygon) const {
  if (polygon.count == 0) return 0.0;
  Eigen::Vector2d lo = polygon.vertices[0];
  Eigen::Vector2d hi = polygon.vertices[0];
  for (int i = 1; i < polygon.count; ++i) {
    lo = lo.cwiseMin(polygon.vertices[static_cast<std::size_t>(i)]);
    hi = hi.cwiseMax(polygon.vertices[static_cast<std::size_t>(i)]);
  }
  if (board_.kind == core::BoardKind::kAprilGrid) return AprilGridInkArea(polygon, lo, hi);
  if (board_.kind == core::BoardKind::kCharuco) return CharucoInkArea(polygon, lo, hi);
  double area = 0.0;  // chessboard
  const int col_min = std::max(0, static_cast<int>(std::floor(lo.x() / pitch_m_)));
  const int col_max = std::min(board_.cols - 1, static_cast<int>(std::floor(hi.x() / pitch_m_)));
  const int row_min = std::max(0, static_cast<int>(std::floor(lo.y() / pitch_m_)));
  const int row_max = std::min(board_.rows - 1, static_cast<int>(std::floor(hi.y() / pitch_m_)));
  for (int row = row_min; row <= row_max; ++row) {
    for (int col = col_min; col <= col_max; ++col) {
      if ((row + col) % 2 != 0) continue;
      area += polygon.ClippedToBox(col * pitch_m_, row * pitch_m_, (col + 1) * pitch_m_, (row + 1) * pitch_m_).Area();
    }
  }
  return area;
}

double BoardTexture::CharucoInkArea(const BoardPolygon& polygon, const Eigen::Vector2d& lo,
                                    const Eigen::Vector2d& hi) const {
  double area = 0.0;
  const int col_min = std::max(0, static_cast<int>(std::floor(lo.x() / pitch_m_)));
  const int col_max = std::min(board_.cols - 1, static_cast<int>(std::floor(hi.x() / pitch_m_)));
  const int row_min = std::max(0, static_cast<int>(std::floor(lo.y() / pitch_m_)));
  const int row_max = std::min(board_.rows - 1, static_cast<int>(std::floor(hi.y() / pitch_m_)));
  for (int row = row_min; row <= row_max; ++row) {
    for (int col = col_min; col <= col_max; ++col) {
      const int marker = square_marker_[static_cast<std::size_t>(row * board_.cols + col)];
      if (marker < 0) {
        area += polygon.ClippedToBox(col * pitch_m_, row * pitch_m_, (col + 1) * pitch_m_, (row + 1) * pitch_m_).Area();
        continue;
      }
      const double origin_x = col * pitch_m_ + marker_offset_m_;
      const double origin_y = row * pitch_m_ + marker_offset_m_;
      const int x_min = std::max(0, static_cast<int>(std::floor((lo.x() - origin_x) / module_m_)));
      const int x_max = std::min(marker_width_ - 1, static_cast<int>(std::floor((hi.x() - origin_x) / module_m_)));
      const int y_min = std::max(0, static_cast<int>(std::floor((lo.y() - origin_y) / module_m_)));
      const int y_max = std::min(marker_width_ - 1, static_cast<int>(std::floor((hi.y() - origin_y) / module_m_)));
      const std::vector<std::uint8_t>& cells = markers_[static_cast<std::size_t>(marker)];
      for (int y = y_min; y <= y_max; ++y) {
        const std::size_t cell_row = static_cast<std::size_t>(marker_width_ - 1 - y);  // rows from the top
        for (int x = x_min; x <= x_max; ++x) {
          if (cells[cell_row * static_cast<std::size_t>(marker_width_) + static_cast<std::size_t>(x)] != 0) continue;
          // The last cell ends at the marker's edge exactly.
          const double x1 = x + 1 == marker_width_ ? origin_x + marker_m_ : origin_x + (x + 1) * module_m_;
          const double y1 = y + 1 == marker_width_ ? origin_y + marker_m_ : origin_y + (y + 1) * module_m_;
          area += polygon.ClippedToBox(origin_x + x * module_m_, origin_y + y * module_m_, x1, y1).Area();
        }
      }
    }
  }
  return area;
}

double BoardTexture::AprilGridInkArea(const BoardPolygon& polygon, const Eigen::Vector2d& lo,
                                      const Eigen::Vector2d& hi) const {
  double area = 0.0;
  if (board_.corner_squares) {
    const int col_min = std::max(0, static_cast<int>(std::floor((lo.x() + gap_m_) / pitch_m_)));
    const int col_max = std::min(board_.cols, static_cast<int>(std::floor((hi.x() + gap_m_) / pitch_m_)));
    const int row_min = std::max(0, static_cast<int>(std::floor((lo.y() + gap_m_) / pitch_m_)));
    const int row_max = std::min(board_.rows, static_cast<int>(std::floor((hi.y() + gap_m_) / pitch_m_)));
    for (int row = row_min; row <= row_max; ++row) {
      for (int col = col_min; col <= col_max; ++col) {
        area += polygon.ClippedToBox(col * pitch_m_ - gap_m_, row * pitch_m_ - gap_m_, col * pitch_m_, row * pitch_m_)
                    .Area();
      }
    }
  }
  // Tags whose modules (their whole total_width image) may meet the box.
  const double image_offset = border_start_ * module_m_;
  const int col_min = std::max(0, static_cast<int>(std::floor((lo.x() - pitch_m_) / pitch_m_)));
  const int col_max = std::min(board_.cols - 1, static_cast<int>(std::floor((hi.x() + image_offset) / pitch_m_)));
  const int row_min = std::max(0, static_cast<int>(std::floor((lo.y() - pitch_m_) / pitch_m_)));
  const int row_max = std::min(board_.rows - 1, static_cast<int>(std::floor((hi.y() + image_offset) / pitch_m_)));
  for (int row = row_min; row <= row_max; ++row) {
    for (int col = col_min; col <= col_max; ++col) {
      // The lower-left corner of the tag's module image.
      const double origin_x = col * pitch_m_ - image_offset;
      const double origin_y = row * pitch_m_ - image_offset;
      const int x_min = std::max(0, static_cast<int>(std::floor((lo.x() - origin_x) / module_m_)));
      const int x_max = std::min(total_width_ - 1, static_cast<int>(std::floor((hi.x() - origin_x) / module_m_)));
      const int y_min = std::max(0, static_cast<int>(std::floor((lo.y() - origin_y) / module_m_)));
      const int y_max = std::min(total_width_ - 1, static_cast<int>(std::floor((hi.y() - origin_y) / module_m_)));
      const std::vector<std::uint8_t>& modules = tags_[static_cast<std::size_t>(row * board_.cols + col)];
      for (int y = y_min; y <= y_max; ++y) {
        const std::size_t image_row = static_cast<std::size_t>(total_width_ - 1 - y);  // rows from the top
        for (int x = x_min; x <= x_max; ++x) {
          if (modules[image_row * static_cast<std::size_t>(total_width_) + static_cast<std::size_t>(x)] != 0) continue;
          area += polygon
                      .ClippedToBox(origin_x + x * module_m_, origin_y + y * module_m_, origin_x + (x + 1) * module_m_,
                                    origin_y + (y + 1) * module_m_)
                      .Area();
        }
      }
    }
  }
  return area;
}

float BoardTexture::ChessboardReflectance(double x_m, double y_m) const {
  const double col = std::floor(x_m / pitch_m_);
  const double row = std::floor(y_m / pitch_m_);
  if (col < 0.0 || row < 0.0 || col >= board_.cols || row >= board_.rows) return 1.0f;
  const bool black = (static_cast<long long>(col) + static_cast<long long>(row)) % 2 == 0;
  return black ? 0.0f : 1.0f;
}

}  // namespace opticap::synthetic::internal
