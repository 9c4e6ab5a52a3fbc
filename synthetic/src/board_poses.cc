#include "opticap/synthetic/board_poses.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <string>

#include <Eigen/Geometry>

#include "opticap/core/error.h"
#include "opticap/synthetic/board_rendering.h"

namespace opticap::synthetic {
namespace {

constexpr int kGridCells = 3;     // intrinsics views aim at a 3 x 3 grid of image cells
constexpr int kSheetEdgeSteps = 8;  // points checked along each edge of the sheet
constexpr double kCornerCellMaxRoll_deg = 10.0;

double Radians(double degrees) { return degrees * std::numbers::pi / 180.0; }

void RequireBoardPoseOption(bool condition, const std::string& problem) {
  if (!condition) throw core::Error("board pose options: " + problem);
}

bool Finite(double value) { return std::isfinite(value); }

std::string FormatPixels(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", value);
  return text;
}

Eigen::Vector3d SheetCentre(const core::CalibrationBoard& board) {
  const Eigen::Vector2d centre = 0.5 * (board.SheetMin_m() + board.SheetMax_m());
  return {centre.x(), centre.y(), 0.0};
}

// The four corners of the printed sheet, in the board frame.
std::vector<Eigen::Vector3d> SheetCorners(const core::CalibrationBoard& board) {
  const Eigen::Vector2d lo = board.SheetMin_m();
  const Eigen::Vector2d hi = board.SheetMax_m();
  return {{lo.x(), lo.y(), 0.0}, {hi.x(), lo.y(), 0.0}, {hi.x(), hi.y(), 0.0}, {lo.x(), hi.y(), 0.0}};
}

// Whether the image holds the point at a pixel the lens maps one to one.
bool PointInImage(const core::Camera& camera, const Eigen::Vector3d& p_in_cam) {
  if (!(p_in_cam.z() > 0.0)) return false;
  const Eigen::Vector2d uv = camera.PixelFromCamera(p_in_cam);
  if (!camera.InImage(uv)) return false;
  const Eigen::Vector3d ray = camera.RayInCamera(uv);
  return (ray.head<2>() - p_in_cam.head<2>() / p_in_cam.z()).norm() < 1e-9;
}

// The shortest tag edge (chessboard: square edge) in the image, pixels.
double ShortestTagEdge_px(const core::CalibrationBoard& board, const std::vector<ProjectedCorner>& corners) {
  double shortest = std::numeric_limits<double>::infinity();
  if (board.kind == core::BoardKind::kAprilGrid) {
    for (std::size_t tag = 0; tag + 3 < corners.size(); tag += 4) {
      for (std::size_t c = 0; c < 4; ++c) {
        shortest = std::min(shortest, (corners[tag + c].uv_px - corners[tag + (c + 1) % 4].uv_px).norm());
      }
    }
    return shortest;
  }
  const int per_row = board.cols - 1;
  for (int j = 0; j < board.rows - 1; ++j) {
    for (int i = 0; i < per_row; ++i) {
      const Eigen::Vector2d& here = corners[static_cast<std::size_t>(j * per_row + i)].uv_px;
      if (i + 1 < per_row) shortest = std::min(shortest, (corners[static_cast<std::size_t>(j * per_row + i + 1)].uv_px - here).norm());
      if (j + 1 < board.rows - 1) {
        shortest = std::min(shortest, (corners[static_cast<std::size_t>((j + 1) * per_row + i)].uv_px - here).norm());
      }
    }
  }
  return shortest;
}

bool AboveFloor(const core::CalibrationBoard& board, const core::Rigid3& world_from_board, double clearance_m) {
  for (const Eigen::Vector3d& corner : SheetCorners(board)) {
    if ((world_from_board * corner).z() < clearance_m) return false;
  }
  return true;
}

Eigen::Matrix3d RotationAbout(const Eigen::Vector3d& axis, double angle_rad) {
  return Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
}

// A tilt uniform in [0, max_rad] about a random axis in the board plane.
Eigen::Matrix3d RandomTilt(double max_rad, SeededRandom& random) {
  const double tilt = max_rad * random.Uniform();
  const double axis_angle = random.Uniform(0.0, 2.0 * std::numbers::pi);
  return RotationAbout(Eigen::Vector3d(std::cos(axis_angle), std::sin(axis_angle), 0.0), tilt);
}

std::vector<core::CameraId> CamerasSeeing(const core::Rig& rig, const core::CalibrationBoard& board,
                                          const core::Rigid3& world_from_board, const BoardPoseOptions& options) {
  std::vector<core::CameraId> ids;
  for (const core::Camera& camera : rig.cameras) {
    if (CameraSeesBoard(camera, board, world_from_board, options)) ids.push_back(camera.id);
  }
  return ids;
}

// One intrinsics view of `camera`, aimed at image cell (cell_x, cell_y) of
// the 3 x 3 grid.
std::optional<core::Rigid3> TryIntrinsicsView(const core::Camera& camera, const core::CalibrationBoard& board,
                                              const BoardPoseOptions& options, int cell_x, int cell_y,
                                              SeededRandom& random) {
  const Eigen::Vector2d extent = board.Extent_m();
  const double width = camera.image_size.width_px;
  const double height = camera.image_size.height_px;
  const double fill = random.Uniform(options.min_fill, options.max_fill);
  const double distance_m = camera.intrinsics.fx_px * extent.x() / (fill * width);
  // Where the board's centre may go with the upright board inside the image.
  const double half_width_px = 0.5 * fill * width;
  const double half_height_px = half_width_px * extent.y() / extent.x() * camera.intrinsics.fy_px / camera.intrinsics.fx_px;
  auto aim = [&](double size, double half, int cell) {
    const double lo = half + kCornerImageMargin_px;
    const double hi = size - 1.0 - half - kCornerImageMargin_px;
    if (hi <= lo) return 0.5 * (size - 1.0);
    // The outer cells hug the image border (the outer quarter of the
    // range), where the lens distorts most; the middle cell its middle.
    const double start = cell == 0 ? 0.0 : (cell == kGridCells - 1 ? 0.75 : 0.375);
    return lo + (start + 0.25 * random.Uniform()) * (hi - lo);
  };
  const Eigen::Vector2d target_px(aim(width, half_width_px, cell_x), aim(height, half_height_px, cell_y));
  const Eigen::Vector3d direction = camera.RayInCamera(target_px).normalized();

  // Upright in the image and facing the camera: board x along image x,
  // board y along image up, board z back along the line of sight.
  const Eigen::Vector3d z_axis = -direction;
  const Eigen::Vector3d x_axis = (Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX().dot(z_axis) * z_axis).normalized();
  const Eigen::Vector3d y_axis = z_axis.cross(x_axis);
  Eigen::Matrix3d upright;
  upright << x_axis, y_axis, z_axis;
  // A rolled board pushed into an image corner leaves the corner empty:
  // views aimed at the four corner cells are held nearly upright.
  const bool corner_cell = cell_x != 1 && cell_y != 1;
  const double max_roll_deg = corner_cell ? std::min(options.max_roll_deg, kCornerCellMaxRoll_deg) : options.max_roll_deg;
  const double roll = random.Uniform(-1.0, 1.0) * Radians(max_roll_deg);
  const Eigen::Matrix3d cam_from_board_rotation =
      upright * RotationAbout(Eigen::Vector3d::UnitZ(), roll) * RandomTilt(Radians(options.max_tilt_deg), random);

  core::Rigid3 cam_from_board;
  cam_from_board.rotation = Eigen::Quaterniond(cam_from_board_rotation).normalized();
  cam_from_board.translation = distance_m * direction - cam_from_board.rotation * SheetCentre(board);
  const core::Rigid3 world_from_board = camera.cam_from_world.Inverse() * cam_from_board;
  if (!AboveFloor(board, world_from_board, options.floor_clearance_m)) return std::nullopt;
  if (!CameraSeesBoard(camera, board, world_from_board, options)) return std::nullopt;
  return world_from_board;
}

// One shared view: the board inside the volume, facing between two cameras.
std::optional<BoardView> TrySharedView(const core::Rig& rig, const core::CalibrationBoard& board,
                                       const BoardPoseOptions& options, SeededRandom& random) {
  const Eigen::Vector3d lo = options.volume.Min();
  const Eigen::Vector3d hi = options.volume.Max();
  const Eigen::Vector3d centre_in_world(random.Uniform(lo.x(), hi.x()), random.Uniform(lo.y(), hi.y()),
                                        random.Uniform(lo.z(), hi.z()));
  const int count = static_cast<int>(rig.cameras.size());
  const int first = random.UniformInt(0, count - 1);
  const Eigen::Vector3d to_first = (rig.cameras[static_cast<std::size_t>(first)].CentreInWorld() - centre_in_world).normalized();
  std::vector<int> partners;
  for (int c = 0; c < count; ++c) {
    if (c == first) continue;
    const Eigen::Vector3d to_other = (rig.cameras[static_cast<std::size_t>(c)].CentreInWorld() - centre_in_world).normalized();
    if (std::acos(std::clamp(to_first.dot(to_other), -1.0, 1.0)) < 2.0 * Radians(options.max_view_angle_deg)) {
      partners.push_back(c);
    }
  }
  if (partners.empty()) return std::nullopt;
  const int second = partners[static_cast<std::size_t>(random.UniformInt(0, static_cast<int>(partners.size()) - 1))];
  const Eigen::Vector3d to_second =
      (rig.cameras[static_cast<std::size_t>(second)].CentreInWorld() - centre_in_world).normalized();
  const Eigen::Vector3d normal = (to_first + to_second).normalized();
  const double half_angle = 0.5 * std::acos(std::clamp(to_first.dot(to_second), -1.0, 1.0));

  // Held upright (board y towards world z where it can be), rolled, then
  // tilted by what the view angle leaves.
  Eigen::Vector3d x_axis = Eigen::Vector3d::UnitZ().cross(normal);
  if (x_axis.norm() < 0.1) x_axis = Eigen::Vector3d::UnitY().cross(normal);
  x_axis.normalize();
  const Eigen::Vector3d y_axis = normal.cross(x_axis);
  Eigen::Matrix3d upright;
  upright << x_axis, y_axis, normal;
  const double roll = random.Uniform(-1.0, 1.0) * Radians(options.max_roll_deg);
  const double spare_tilt = std::max(0.0, std::min(Radians(options.max_tilt_deg), Radians(options.max_view_angle_deg) - half_angle));
  const Eigen::Matrix3d world_from_board_rotation =
      upright * RotationAbout(Eigen::Vector3d::UnitZ(), roll) * RandomTilt(spare_tilt, random);

  BoardView view;
  view.world_from_board.rotation = Eigen::Quaterniond(world_from_board_rotation).normalized();
  view.world_from_board.translation = centre_in_world - view.world_from_board.rotation * SheetCentre(board);
  if (!AboveFloor(board, view.world_from_board, options.floor_clearance_m)) return std::nullopt;
  view.camera_ids = CamerasSeeing(rig, board, view.world_from_board, options);
  if (view.camera_ids.size() < 2) return std::nullopt;
  return view;
}

}  // namespace

void BoardPoseOptions::Check() const {
  RequireBoardPoseOption(views_per_camera >= 0 && views_per_camera <= 100000, "views_per_camera must be in [0, 100000]");
  RequireBoardPoseOption(shared_views >= 0 && shared_views <= 100000, "shared_views must be in [0, 100000]");
  RequireBoardPoseOption(volume.size_m.allFinite() && (volume.size_m.array() > 0.0).all(), "volume sides must be positive");
  RequireBoardPoseOption(Finite(min_fill) && Finite(max_fill) && min_fill > 0.0 && min_fill <= max_fill && max_fill <= 1.0,
          "fills must satisfy 0 < min_fill <= max_fill <= 1");
  RequireBoardPoseOption(Finite(max_tilt_deg) && max_tilt_deg >= 0.0 && max_tilt_deg < 90.0, "max_tilt_deg must be in [0, 90)");
  RequireBoardPoseOption(Finite(max_roll_deg) && max_roll_deg >= 0.0 && max_roll_deg <= 180.0, "max_roll_deg must be in [0, 180]");
  RequireBoardPoseOption(Finite(max_view_angle_deg) && max_view_angle_deg > 0.0 && max_view_angle_deg < 90.0,
          "max_view_angle_deg must be in (0, 90)");
  RequireBoardPoseOption(Finite(min_tag_px) && min_tag_px >= 0.0, "min_tag_px must be >= 0");
  RequireBoardPoseOption(Finite(floor_clearance_m), "floor_clearance_m must be finite");
  RequireBoardPoseOption(max_attempts >= 1, "max_attempts must be at least 1");
}

bool CameraSeesBoard(const core::Camera& camera, const core::CalibrationBoard& board,
                     const core::Rigid3& world_from_board, const BoardPoseOptions& options) {
  const core::Rigid3 board_from_world = world_from_board.Inverse();
  const Eigen::Vector3d camera_in_board = board_from_world * camera.CentreInWorld();
  const Eigen::Vector3d line_of_sight = (camera_in_board - SheetCentre(board)).normalized();
  if (!(line_of_sight.z() >= std::cos(Radians(options.max_view_angle_deg)))) return false;

  const core::Rigid3 cam_from_board = camera.cam_from_world * world_from_board;
  const std::vector<Eigen::Vector3d> sheet = SheetCorners(board);
  for (std::size_t edge = 0; edge < sheet.size(); ++edge) {
    const Eigen::Vector3d& a = sheet[edge];
    const Eigen::Vector3d& b = sheet[(edge + 1) % sheet.size()];
    for (int step = 0; step < kSheetEdgeSteps; ++step) {
      const Eigen::Vector3d p_in_board = a + (b - a) * (static_cast<double>(step) / kSheetEdgeSteps);
      if (!PointInImage(camera, cam_from_board * p_in_board)) return false;
    }
  }
  const std::vector<ProjectedCorner> corners = ProjectBoardCorners(camera, board, world_from_board);
  for (const ProjectedCorner& corner : corners) {
    if (!corner.visible) return false;
  }
  return ShortestTagEdge_px(board, corners) >= options.min_tag_px;
}

std::vector<BoardView> GenerateBoardViews(const core::Rig& rig, const core::CalibrationBoard& board,
                                          const BoardPoseOptions& options, SeededRandom& random) {
  options.Check();
  board.Check();
  rig.Check();
  std::vector<BoardView> views;
  for (const core::Camera& camera : rig.cameras) {
    for (int k = 0; k < options.views_per_camera; ++k) {
      const int cell = k % (kGridCells * kGridCells);
      std::optional<core::Rigid3> world_from_board;
      for (int attempt = 0; attempt < options.max_attempts && !world_from_board; ++attempt) {
        world_from_board = TryIntrinsicsView(camera, board, options, cell % kGridCells, cell / kGridCells, random);
      }
      if (!world_from_board) {
        throw core::Error("board views: camera '" + camera.name + "' sees the board whole in none of " +
                          std::to_string(options.max_attempts) + " poses tried for image cell " +
                          std::to_string(cell) + " (board too large or too small for the image?)");
      }
      views.push_back({*world_from_board, CamerasSeeing(rig, board, *world_from_board, options)});
    }
  }
  if (options.shared_views > 0 && rig.cameras.size() < 2) {
    throw core::Error("board views: shared views need at least two cameras");
  }
  for (int k = 0; k < options.shared_views; ++k) {
    std::optional<BoardView> view;
    for (int attempt = 0; attempt < options.max_attempts && !view; ++attempt) {
      view = TrySharedView(rig, board, options, random);
    }
    if (!view) {
      throw core::Error("board views: in " + std::to_string(options.max_attempts) +
                        " poses tried inside the volume, no two cameras saw the board whole with tags of at least " +
                        FormatPixels(options.min_tag_px) + " px (a larger board is needed for this rig)");
    }
    views.push_back(std::move(*view));
  }
  return views;
}

}  // namespace opticap::synthetic
