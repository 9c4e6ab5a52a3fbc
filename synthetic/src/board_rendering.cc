#include "opticap/synthetic/board_rendering.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include "board_texture.h"
#include "opticap/core/error.h"
#include "undistortion_grid.h"

namespace opticap::synthetic {
namespace {

void RequireBoardImagingOption(bool condition, const std::string& problem) {
  if (!condition) throw core::Error("board imaging options: " + problem);
}

bool InUnitRange(double value) { return std::isfinite(value) && value >= 0.0 && value <= 1.0; }

// The fractional part of a number, in [0, 1).
double Fraction(double value) { return value - std::floor(value); }

// A point the board plane shows along a ray: its grey level and a key that
// is the same for two points only if the segment between them has that grey
// level throughout (both in one convex region of constant colour).
struct Sample {
  float level = 0.0f;
  std::int64_t region = 0;
};

// Keys of regions off the printed side (negative; the sheet's cells are >= 0).
constexpr std::int64_t kMissRegion = -1;       // the ray does not meet the plane in front of the camera
constexpr std::int64_t kBackRegion = -2;       // the sheet seen from behind
constexpr std::int64_t kOffSheetRegion = -16;  // minus 0..8: the eight convex pieces around the sheet

constexpr double kRayGridSpacing_px = 2.0;

class BoardScene {
 public:
  BoardScene(const core::Camera& camera, const core::CalibrationBoard& board, const core::Rigid3& world_from_board,
             const BoardImagingOptions& options)
      : board_(board), texture_(board), options_(options) {
    const core::Rigid3 board_from_cam = world_from_board.Inverse() * camera.cam_from_world.Inverse();
    rotation_ = board_from_cam.RotationMatrix();
    centre_in_board_ = board_from_cam.translation;
    front_ = centre_in_board_.z() > 0.0;
    pitch_m_ = board.Pitch_m();
    gap_m_ = board.kind == core::BoardKind::kAprilGrid ? board.tag_spacing * board.tag_size_m : 0.0;
    half_gap_m_ = 0.5 * gap_m_;
    marker_offset_m_ = board.kind == core::BoardKind::kCharuco ? 0.5 * (board.tag_size_m - board.marker_size_m) : 0.0;
    marker_cells_ =
        board.kind == core::BoardKind::kCharuco ? core::ArucoDictionaryInfo(board.aruco_dictionary).marker_bits + 2 : 0;
    module_m_ = board.ModuleSize_m();
    sheet_min_ = board.SheetMin_m();
    sheet_max_ = board.SheetMax_m();
    back_level_ = static_cast<float>(0.5 * (options.white_level + options.black_level));
  }

  // The mean grey level over the convex patch of the board plane that the
  // rays through a pixel's four corners (x, y, 1) bound, by exact areas of
  // ink, paper and background; nullopt when a corner's ray misses the plane.
  // (The patch's weight is uniform in board area; across one pixel that
  // differs from uniform in image area by the change in scale over a pixel,
  // far below a thousandth except at grazing views.)
  std::optional<float> PatchLevel(const std::array<Eigen::Vector2d, 4>& corners) const {
    internal::BoardPolygon patch;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d direction =
          rotation_.col(0) * corners[static_cast<std::size_t>(i)].x() +
          rotation_.col(1) * corners[static_cast<std::size_t>(i)].y() + rotation_.col(2);
      const double t = -centre_in_board_.z() / direction.z();
      if (!(t > 0.0) || !std::isfinite(t)) return std::nullopt;
      patch.vertices[static_cast<std::size_t>(i)] = {centre_in_board_.x() + t * direction.x(),
                                                     centre_in_board_.y() + t * direction.y()};
    }
    patch.count = 4;
    const double area = patch.Area();
    if (!(area > 0.0)) return std::nullopt;
    const double sheet = std::min(area, texture_.SheetArea(patch));
    double level = options_.background_level * (area - sheet);
    if (front_) {
      const double ink = std::min(sheet, texture_.InkArea(patch));
      level += options_.white_level * (sheet - ink) + options_.black_level * ink;
    } else {
      level += back_level_ * sheet;
    }
    return static_cast<float>(level / area);
  }

  // What the ray (x, y, 1) of the camera frame sees.
  Sample Look(double x, double y) const {
    const Eigen::Vector3d direction = rotation_.col(0) * x + rotation_.col(1) * y + rotation_.col(2);
    const double t = -centre_in_board_.z() / direction.z();
    if (!(t > 0.0) || !std::isfinite(t)) return {static_cast<float>(options_.background_level), kMissRegion};
    const double px = centre_in_board_.x() + t * direction.x();
    const double py = centre_in_board_.y() + t * direction.y();
    if (!texture_.OnSheet(px, py)) {
      const int side_x = px < sheet_min_.x() ? 0 : (px < sheet_max_.x() ? 1 : 2);
      const int side_y = py < sheet_min_.y() ? 0 : (py < sheet_max_.y() ? 1 : 2);
      return {static_cast<float>(options_.background_level), kOffSheetRegion - (side_y * 3 + side_x)};
    }
    if (!front_) return {back_level_, kBackRegion};
    const float reflectance = texture_.Reflectance(px, py);
    const float level = static_cast<float>(options_.black_level) +
                        reflectance * static_cast<float>(options_.white_level - options_.black_level);
    return {level, CellOf(px, py)};
  }

 private:
  // The convex cell of constant colour holding a point of the sheet: a
  // module of the nearest tag (AprilGrid; modules beyond the tag's own are
  // paper; with corner squares, the gap around a tag in rectangles that
  // hold either paper or a corner square), a square (chessboard; beyond
  // the pattern, paper), or a ChArUco square: black, or a marker's cell, or
  // one of four strips of paper around the marker; clipped by the sheet.
  std::int64_t CellOf(double px, double py) const {
    constexpr std::int64_t kSpan = std::int64_t{1} << 21;  // room for any module index of a sheet
    if (board_.kind != core::BoardKind::kAprilGrid) {
      const double col = std::floor(px / pitch_m_);
      const double row = std::floor(py / pitch_m_);
      const std::int64_t square = (static_cast<std::int64_t>(row) + 2) * kSpan + static_cast<std::int64_t>(col) + 2;
      if (board_.kind == core::BoardKind::kChessboard) return square;
      std::int64_t part = 0;  // the whole square
      if (board_.CharucoMarkerId(static_cast<int>(col), static_cast<int>(row)) >= 0) {
        const double u = px - col * pitch_m_ - marker_offset_m_;
        const double v = py - row * pitch_m_ - marker_offset_m_;
        const double marker_m = board_.marker_size_m;
        if (u < 0.0) {
          part = 1;
        } else if (u >= marker_m) {
          part = 2;
        } else if (v < 0.0) {
          part = 3;
        } else if (v >= marker_m) {
          part = 4;
        } else {
          // As BoardTexture picks a marker's cell.
          const int cell_x = std::min(marker_cells_ - 1, static_cast<int>(u / module_m_));
          const int cell_y = std::min(marker_cells_ - 1, static_cast<int>(v / module_m_));
          part = 5 + cell_y * marker_cells_ + cell_x;
        }
      }
      return square * 128 + part;  // parts < 5 + 9 * 9
    }
    const int col = std::clamp(static_cast<int>(std::floor((px + half_gap_m_) / pitch_m_)), 0, board_.cols - 1);
    const int row = std::clamp(static_cast<int>(std::floor((py + half_gap_m_) / pitch_m_)), 0, board_.rows - 1);
    auto module_x = static_cast<std::int64_t>(std::floor((px - col * pitch_m_) / module_m_)) + kSpan / 2;
    auto module_y = static_cast<std::int64_t>(std::floor((py - row * pitch_m_) / module_m_)) + kSpan / 2;
    if (board_.corner_squares) {
      const double u = px - col * pitch_m_;
      const double v = py - row * pitch_m_;
      const double s = board_.tag_size_m;
      if (!(u >= 0.0 && u < s && v >= 0.0 && v < s)) {
        // Outside the tag: 5 x 5 rectangles split at -gap, 0, s, s + gap,
        // numbered below any module's index.
        auto band = [this, s](double w) { return w < -gap_m_ ? 0 : w < 0.0 ? 1 : w < s ? 2 : w < s + gap_m_ ? 3 : 4; };
        module_x = 0;
        module_y = band(u) * 5 + band(v);
      }
    }
    // Unsigned, so that a huge board wraps instead of overflowing; two
    // corners of one pixel never lie 2^21 modules apart.
    const std::uint64_t tag = static_cast<std::uint64_t>(row) * static_cast<std::uint64_t>(board_.cols) +
                              static_cast<std::uint64_t>(col);
    const std::uint64_t key = (tag * kSpan + static_cast<std::uint64_t>(module_y)) * kSpan +
                              static_cast<std::uint64_t>(module_x);
    return static_cast<std::int64_t>(key & (~std::uint64_t{0} >> 1));  // >= 0, apart from the off-sheet keys
  }

  const core::CalibrationBoard& board_;
  internal::BoardTexture texture_;
  const BoardImagingOptions& options_;
  Eigen::Matrix3d rotation_;
  Eigen::Vector3d centre_in_board_;
  bool front_ = true;
  double pitch_m_ = 0.0;
  double gap_m_ = 0.0;
  double half_gap_m_ = 0.0;
  double module_m_ = 0.0;
  double marker_offset_m_ = 0.0;
  int marker_cells_ = 0;
  Eigen::Vector2d sheet_min_;
  Eigen::Vector2d sheet_max_;
  float back_level_ = 0.0f;
};

// Subsample offsets within a pixel, in [-0.5, 0.5): an n-rooks pattern, n²
// points whose x offsets are all distinct and evenly spaced, and so are
// their y offsets.
std::vector<Eigen::Vector2d> SubsampleOffsets(int n) {
  std::vector<Eigen::Vector2d> offsets;
  const double count = static_cast<double>(n) * n;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) offsets.emplace_back((i * n + j + 0.5) / count, (j * n + i + 0.5) / count);
  }
  return offsets;
}

// One row of a separable Gaussian kernel of standard deviation sigma,
// normalised; radius ceil(4 sigma).
std::vector<float> GaussianKernel(double sigma) {
  const int radius = std::max(1, static_cast<int>(std::ceil(4.0 * sigma)));
  std::vector<float> kernel(static_cast<std::size_t>(2 * radius + 1));
  double sum = 0.0;
  for (int i = -radius; i <= radius; ++i) sum += std::exp(-0.5 * i * i / (sigma * sigma));
  for (int i = -radius; i <= radius; ++i) {
    kernel[static_cast<std::size_t>(i + radius)] = static_cast<float>(std::exp(-0.5 * i * i / (sigma * sigma)) / sum);
  }
  return kernel;
}

// Blurs a width x height float image in place, edges extended.
void Blur(std::vector<float>& pixels, int width, int height, double sigma) {
  const std::vector<float> kernel = GaussianKernel(sigma);
  const int radius = static_cast<int>(kernel.size() / 2);
  std::vector<float> line(static_cast<std::size_t>(std::max(width, height)));
  for (int y = 0; y < height; ++y) {
    float* row = &pixels[static_cast<std::size_t>(y) * width];
    std::copy(row, row + width, line.begin());
    for (int x = 0; x < width; ++x) {
      float sum = 0.0f;
      for (int k = -radius; k <= radius; ++k) {
        sum += kernel[static_cast<std::size_t>(k + radius)] * line[static_cast<std::size_t>(std::clamp(x + k, 0, width - 1))];
      }
      row[x] = sum;
    }
  }
  for (int x = 0; x < width; ++x) {
    for (int y = 0; y < height; ++y) line[static_cast<std::size_t>(y)] = pixels[static_cast<std::size_t>(y) * width + x];
    for (int y = 0; y < height; ++y) {
      float sum = 0.0f;
      for (int k = -radius; k <= radius; ++k) {
        sum += kernel[static_cast<std::size_t>(k + radius)] * line[static_cast<std::size_t>(std::clamp(y + k, 0, height - 1))];
      }
      pixels[static_cast<std::size_t>(y) * width + x] = sum;
    }
  }
}

void CheckCamera(const core::Camera& camera) {
  if (camera.image_size.width_px <= 0 || camera.image_size.height_px <= 0) {
    throw core::Error("camera '" + camera.name + "': image size is not positive");
  }
  if (!(camera.intrinsics.fx_px > 0.0) || !(camera.intrinsics.fy_px > 0.0)) {
    throw core::Error("camera '" + camera.name + "': focal length is not positive");
  }
}

}  // namespace

void BoardImagingOptions::Check() const {
  RequireBoardImagingOption(format == core::PixelFormat::kMono8 || format == core::PixelFormat::kMono16, "unknown pixel format");
  RequireBoardImagingOption(InUnitRange(white_level), "white_level must be in [0, 1]");
  RequireBoardImagingOption(InUnitRange(black_level), "black_level must be in [0, 1]");
  RequireBoardImagingOption(InUnitRange(background_level), "background_level must be in [0, 1]");
  RequireBoardImagingOption(black_level < white_level, "black_level must be below white_level");
  RequireBoardImagingOption(supersampling >= 1 && supersampling <= 16, "supersampling must be in 1..16");
  RequireBoardImagingOption(std::isfinite(psf_sigma_px) && psf_sigma_px >= 0.0 && psf_sigma_px <= 20.0,
          "psf_sigma_px must be in [0, 20]");
  RequireBoardImagingOption(std::isfinite(noise_sigma) && noise_sigma >= 0.0 && noise_sigma <= 1.0, "noise_sigma must be in [0, 1]");
}

void RenderBoardImage(const core::Camera& camera, const core::CalibrationBoard& board,
                      const core::Rigid3& world_from_board, const BoardImagingOptions& options, SeededRandom& random,
                      core::Image& image) {
  options.Check();
  board.Check();
  CheckCamera(camera);
  const int width = camera.image_size.width_px;
  const int height = camera.image_size.height_px;
  const BoardScene scene(camera, board, world_from_board, options);
  const std::vector<Eigen::Vector2d> offsets = SubsampleOffsets(options.supersampling);
  const float sample_weight = 1.0f / static_cast<float>(offsets.size());
  // Per-pixel shifts of the subsample pattern: the R2 low-discrepancy
  // sequence over the pixel index (deterministic, not random).
  constexpr double kPlastic = 1.32471795724474602596;
  constexpr double kShiftX = 1.0 / kPlastic;
  constexpr double kShiftY = 1.0 / (kPlastic * kPlastic);

  // One row of pixel corners: corner i of row j is at pixel (i - 0.5, j - 0.5),
  // with its undistorted ray and what that ray sees.
  struct CornerRow {
    std::vector<Eigen::Vector2d> rays;
    std::vector<Sample> samples;
  };
  // Undistorted rays from exact nodes every kRayGridSpacing_px, bilinear in
  // between (UndistortionGrid: error below 1e-4 px for real lenses); none
  // needed for a lens without distortion.
  const core::Intrinsics& k = camera.intrinsics;
  const std::array<double, 8> coefficients = camera.distortion.Coefficients();
  const bool distorted = std::any_of(coefficients.begin(), coefficients.end(), [](double c) { return c != 0.0; });
  UndistortionGrid grid;
  if (distorted) grid.Build(camera, -0.5, -0.5, width - 0.5, height - 0.5, kRayGridSpacing_px);
  std::vector<double> ray_x(static_cast<std::size_t>(width) + 1), ray_y(static_cast<std::size_t>(width) + 1);
  auto corner_row = [&](int j, CornerRow& row) {
    row.rays.resize(static_cast<std::size_t>(width) + 1);
    row.samples.resize(static_cast<std::size_t>(width) + 1);
    if (distorted) {
      grid.UndistortRow(j - 0.5, -0.5, 1.0, width + 1, ray_x.data(), ray_y.data());
    }
    for (int i = 0; i <= width; ++i) {
      const auto index = static_cast<std::size_t>(i);
      const Eigen::Vector2d ray =
          distorted ? Eigen::Vector2d(ray_x[index], ray_y[index]) : DistortedFromPixel(k, {i - 0.5, j - 0.5});
      row.rays[index] = ray;
      row.samples[index] = scene.Look(ray.x(), ray.y());
    }
  };

  std::vector<float> levels(static_cast<std::size_t>(width) * height);
  CornerRow above, below;
  corner_row(0, above);
  for (int v = 0; v < height; ++v) {
    corner_row(v + 1, below);
    for (int u = 0; u < width; ++u) {
      const auto i = static_cast<std::size_t>(u);
      const Sample& s00 = above.samples[i];
      float level = s00.level;
      // When the pixel's four corners see one convex region of one colour,
      // so does the whole pixel.
      const bool uniform = above.samples[i + 1].region == s00.region && below.samples[i].region == s00.region &&
                           below.samples[i + 1].region == s00.region;
      if (!uniform) {
        const Eigen::Vector2d& r00 = above.rays[i];
        const Eigen::Vector2d& r10 = above.rays[i + 1];
        const Eigen::Vector2d& r01 = below.rays[i];
        const Eigen::Vector2d& r11 = below.rays[i + 1];
        if (const std::optional<float> patch = scene.PatchLevel({r00, r10, r11, r01})) {
          level = *patch;
        } else {
          // A corner's ray misses the plane (the board's horizon crosses
          // the pixel): the mean of subsamples, their rays interpolated
          // between the corners'.
          const double index = static_cast<double>(v) * width + u;
          const double shift_x = Fraction(0.5 + index * kShiftX);
          const double shift_y = Fraction(0.5 + index * kShiftY);
          float sum = 0.0f;
          for (const Eigen::Vector2d& offset : offsets) {
            const double a = Fraction(offset.x() + shift_x);
            const double b = Fraction(offset.y() + shift_y);
            const Eigen::Vector2d ray = (1.0 - b) * ((1.0 - a) * r00 + a * r10) + b * ((1.0 - a) * r01 + a * r11);
            sum += scene.Look(ray.x(), ray.y()).level;
          }
          level = sum * sample_weight;
        }
      }
      levels[static_cast<std::size_t>(v) * width + u] = level;
    }
    std::swap(above, below);
  }

  if (options.psf_sigma_px > 0.0) Blur(levels, width, height, options.psf_sigma_px);
  if (options.noise && options.noise_sigma > 0.0) {
    for (float& level : levels) level += static_cast<float>(options.noise_sigma * random.Normal());
  }

  image = core::Image(camera.image_size, options.format);
  const double max_grey = core::MaxGreyLevel(options.format);
  for (int v = 0; v < height; ++v) {
    const float* row = &levels[static_cast<std::size_t>(v) * width];
    if (options.format == core::PixelFormat::kMono16) {
      std::span<std::uint16_t> out = image.Row16(v);
      for (int u = 0; u < width; ++u) {
        out[static_cast<std::size_t>(u)] =
            static_cast<std::uint16_t>(std::lround(std::clamp(static_cast<double>(row[u]), 0.0, 1.0) * max_grey));
      }
    } else {
      std::span<std::uint8_t> out = image.Row8(v);
      for (int u = 0; u < width; ++u) {
        out[static_cast<std::size_t>(u)] =
            static_cast<std::uint8_t>(std::lround(std::clamp(static_cast<double>(row[u]), 0.0, 1.0) * max_grey));
      }
    }
  }
}

std::vector<ProjectedCorner> ProjectBoardCorners(const core::Camera& camera, const core::CalibrationBoard& board,
                                                 const core::Rigid3& world_from_board) {
  const std::vector<core::BoardCorner> corners = board.Corners();
  const core::Rigid3 cam_from_board = camera.cam_from_world * world_from_board;
  // The camera sees the printed side when its centre is on the board's +z side.
  const bool facing = (world_from_board.Inverse() * camera.CentreInWorld()).z() > 0.0;
  const double width = camera.image_size.width_px;
  const double height = camera.image_size.height_px;
  std::vector<ProjectedCorner> projected;
  projected.reserve(corners.size());
  for (const core::BoardCorner& corner : corners) {
    ProjectedCorner out;
    out.tag_id = corner.tag_id;
    out.corner = corner.corner;
    const Eigen::Vector3d p_in_cam = cam_from_board * corner.p_in_board;
    if (p_in_cam.z() > 0.0) {
      out.uv_px = camera.PixelFromCamera(p_in_cam);
      const bool inside = out.uv_px.x() >= kCornerImageMargin_px - 0.5 && out.uv_px.y() >= kCornerImageMargin_px - 0.5 &&
                          out.uv_px.x() <= width - 0.5 - kCornerImageMargin_px &&
                          out.uv_px.y() <= height - 0.5 - kCornerImageMargin_px;
      bool one_to_one = false;
      if (inside) {
        // Far outside a lens's field the distortion polynomial can fold
        // back into the image; such a point does not map back to its ray.
        const Eigen::Vector3d ray = camera.RayInCamera(out.uv_px);
        one_to_one = (ray.head<2>() - p_in_cam.head<2>() / p_in_cam.z()).norm() < 1e-9;
      }
      out.visible = facing && inside && one_to_one;
    }
    projected.push_back(out);
  }
  return projected;
}

}  // namespace opticap::synthetic
