#include "opticap/calib/calibration_pictures.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "opticap/core/error.h"
#include "opticap/io/image_file.h"
#include "raster_canvas.h"

namespace opticap::calib {
namespace pictures_internal {

using raster::PixelRect;
using raster::RasterCanvas;
using raster::Rgb;

constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kInk{30, 30, 30};
constexpr Rgb kSoftInk{90, 90, 90};
constexpr Rgb kGrid{232, 232, 232};
constexpr Rgb kPanelBorder{200, 200, 200};
constexpr Rgb kVolumeFill{215, 215, 215};
constexpr Rgb kVolumeEdge{140, 140, 140};
constexpr Rgb kAxisX{215, 35, 35};
constexpr Rgb kAxisY{30, 150, 40};
constexpr Rgb kAxisZ{40, 80, 215};

// Camera colours, distinct on white and from one another; they repeat after
// ten cameras (the names tell those apart).
constexpr std::array<Rgb, 10> kCameraColours = {{{31, 119, 180},
                                                 {255, 127, 14},
                                                 {44, 160, 44},
                                                 {214, 39, 40},
                                                 {148, 103, 189},
                                                 {140, 86, 75},
                                                 {227, 119, 194},
                                                 {0, 120, 120},
                                                 {188, 189, 34},
                                                 {23, 190, 207}}};

// The rig picture's frame (pixels).
constexpr int kRigWidth = 1600;
constexpr int kMargin = 24;
constexpr int kTitleBand = 56;    // above the panels
constexpr int kFooterBand = 64;   // below them: scale bar and legend
constexpr int kPanelPad = 48;     // around the drawing inside a panel, room for names
constexpr int kPanelTitle = 34;   // the panel's own title, inside its top
constexpr int kMaxPanelHeight = 760;
constexpr int kMinPanelHeight = 240;

// The residual picture's frame (pixels).
constexpr int kImageBoxWidth = 360;
constexpr int kResidualPanelPad = 12;
constexpr int kResidualPanelTitle = 50;   // two lines of text above the image
constexpr int kResidualPanelFooter = 30;  // the line scale below it
constexpr int kResidualGap = 16;
constexpr int kResidualColumns = 4;
constexpr int kResidualFooterBand = 78;   // the colour key
constexpr int kResidualMinWidth = 1540;   // room for the key and its note
constexpr double kLineTargetPx = 12.0;    // an RMS residual drawn about this long

Rgb CameraColour(std::size_t index) { return kCameraColours[index % kCameraColours.size()]; }

PixelRect ToPixelRect(const PictureRect& rect) { return {rect.x_px, rect.y_px, rect.width_px, rect.height_px}; }

std::string Format(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

// The 1-2-5 step at or below (or, with `up`, at or above) `value` > 0.
double NiceStep(double value, bool up) {
  const double decade = std::pow(10.0, std::floor(std::log10(value)));
  const std::array<double, 4> steps = {1.0, 2.0, 5.0, 10.0};
  if (up) {
    for (const double step : steps) {
      if (step * decade >= value * (1.0 - 1e-12)) return step * decade;
    }
    return 10.0 * decade;
  }
  double best = decade;
  for (const double step : steps) {
    if (step * decade <= value * (1.0 + 1e-12)) best = step * decade;
  }
  return best;
}

// A metre figure without needless digits: "1 m", "0.5 m", "20 m".
std::string MetreText(double metres) {
  std::string text = Format(metres >= 1.0 ? "%.0f" : metres >= 0.1 ? "%.1f" : "%.2f", metres);
  return text + " m";
}

std::string PixelText(double value) {
  return Format(value >= 10.0 ? "%.0f" : value >= 1.0 ? "%.1f" : value >= 0.1 ? "%.2f" : "%.3f", value);
}

void DrawTextWithBackground(RasterCanvas& canvas, const PixelRect& box, const std::string& text, Rgb colour,
                            int scale) {
  canvas.FillRect({box.x_px - 2, box.y_px - 2, box.width_px + 4, box.height_px + 4}, kWhite, 0.85);
  canvas.DrawText(box.x_px, box.y_px, text, colour, scale);
}

// ---- the rig picture -------------------------------------------------------

// What is drawn of one camera, in the world frame.
struct CameraFigure {
  Eigen::Vector3d centre;
  Eigen::Vector3d axis_end;         // the optical axis ends here
  bool axis_meets_floor = false;
  std::array<Eigen::Vector3d, 4> corners;  // the frustum's far corners, image order
};

void CheckFinite(const Eigen::Vector3d& value, const std::string& what) {
  if (!value.allFinite()) throw core::Error("the rig picture cannot show " + what + ": it is not finite");
}

// The frustum and axis lengths scale with the scene: `size_m` is the
// largest side of the box around the camera centres and the volume.
std::vector<CameraFigure> CameraFigures(const core::Rig& rig, double size_m) {
  std::vector<CameraFigure> figures;
  const double depth_m = 0.08 * size_m;
  for (const core::Camera& camera : rig.cameras) {
    CameraFigure figure;
    const core::Rigid3 world_from_cam = camera.cam_from_world.Inverse();
    figure.centre = world_from_cam.translation;
    CheckFinite(figure.centre, "camera " + camera.name + "'s centre");
    const Eigen::Vector3d axis = world_from_cam.rotation * Eigen::Vector3d::UnitZ();
    CheckFinite(axis, "camera " + camera.name + "'s optical axis");
    // To the floor when it looks down and meets it within twice the scene's
    // size; else a quarter of that size.
    const double to_floor = axis.z() < -1e-3 ? -figure.centre.z() / axis.z() : -1.0;
    figure.axis_meets_floor = to_floor > 0.0 && to_floor < 2.0 * size_m;
    figure.axis_end = figure.centre + (figure.axis_meets_floor ? to_floor : 0.25 * size_m) * axis;
    const double w = camera.image_size.width_px - 1.0;
    const double h = camera.image_size.height_px - 1.0;
    const std::array<Eigen::Vector2d, 4> image_corners = {
        Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(w, 0.0), Eigen::Vector2d(w, h), Eigen::Vector2d(0.0, h)};
    for (std::size_t i = 0; i < 4; ++i) {
      Eigen::Vector3d ray = Eigen::Vector3d::UnitZ();
      if (camera.image_size.width_px > 0 && camera.image_size.height_px > 0 && camera.intrinsics.fx_px > 0.0 &&
          camera.intrinsics.fy_px > 0.0) {
        ray = camera.RayInCamera(image_corners[i]);
      }
      if (!ray.allFinite() || ray.z() <= 0.0) ray = Eigen::Vector3d::UnitZ();
      figure.corners[i] = world_from_cam * (depth_m / ray.norm() * ray);
    }
    figures.push_back(figure);
  }
  return figures;
}

struct WorldBox {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d max = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  void Add(const Eigen::Vector3d& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
};

double SceneSize(const core::Rig& rig, const std::optional<CapturePictureVolume>& volume) {
  WorldBox box;
  box.Add(Eigen::Vector3d::Zero());
  for (const core::Camera& camera : rig.cameras) {
    const Eigen::Vector3d centre = camera.cam_from_world.Inverse().translation;
    CheckFinite(centre, "camera " + camera.name + "'s centre");
    box.Add(centre);
  }
  if (volume) {
    CheckFinite(volume->min_m, "the volume's corner");
    CheckFinite(volume->max_m, "the volume's corner");
    box.Add(volume->min_m);
    box.Add(volume->max_m);
  }
  return std::max((box.max - box.min).maxCoeff(), 1.0);
}

struct RigScene {
  RigPictureLayout layout;
  std::vector<CameraFigure> figures;
  double grid_m = 1.0;  // also the scale bar's length
};

RigScene LayoutRig(const core::Rig& rig, const std::optional<CapturePictureVolume>& volume) {
  RigScene scene;
  const double size_m = SceneSize(rig, volume);
  scene.figures = CameraFigures(rig, size_m);
  WorldBox box;
  // The world axes, 1 m long, and room for their names.
  box.Add(Eigen::Vector3d::Zero());
  box.Add(Eigen::Vector3d(1.2, 1.2, 1.2));
  for (const CameraFigure& figure : scene.figures) {
    box.Add(figure.centre);
    box.Add(figure.axis_end);
    for (const Eigen::Vector3d& corner : figure.corners) box.Add(corner);
  }
  if (volume) {
    box.Add(volume->min_m);
    box.Add(volume->max_m);
  }
  // At least 3 m a side, so that a rig without cameras does not show the
  // world axes alone across the whole picture.
  const Eigen::Vector3d span = (box.max - box.min).cwiseMax(3.0);
  const Eigen::Vector3d middle = 0.5 * (box.min + box.max);

  RigPictureLayout& layout = scene.layout;
  const int panel_width = (kRigWidth - 3 * kMargin) / 2;
  const double inner_width = panel_width - 2.0 * kPanelPad;
  const double inner_height_max = kMaxPanelHeight - kPanelTitle - 2.0 * kPanelPad;
  layout.px_per_m =
      std::min({inner_width / span.x(), inner_height_max / span.y(), inner_height_max / span.z()});
  const double inner_height = std::max(span.y(), span.z()) * layout.px_per_m;
  const int panel_height =
      std::max(kMinPanelHeight, static_cast<int>(std::ceil(inner_height)) + kPanelTitle + 2 * kPanelPad);
  layout.top_panel = {kMargin, kTitleBand, panel_width, panel_height};
  layout.side_panel = {2 * kMargin + panel_width, kTitleBand, panel_width, panel_height};
  layout.size = {kRigWidth, kTitleBand + panel_height + kFooterBand};
  // Each view centred in its panel's drawing area (below the panel title).
  const double centre_y = kTitleBand + kPanelTitle + 0.5 * (panel_height - kPanelTitle);
  const double top_centre_x = layout.top_panel.x_px + 0.5 * panel_width;
  const double side_centre_x = layout.side_panel.x_px + 0.5 * panel_width;
  // Whole-pixel origins keep lines at round metres on the same pixels in both views.
  layout.top_origin_px = Eigen::Vector2d(std::round(top_centre_x - layout.px_per_m * middle.x()),
                                         std::round(centre_y + layout.px_per_m * middle.y()));
  layout.side_origin_px = Eigen::Vector2d(std::round(side_centre_x - layout.px_per_m * middle.x()),
                                          std::round(centre_y + layout.px_per_m * middle.z()));
  scene.grid_m = NiceStep(150.0 / layout.px_per_m, false);
  return scene;
}

enum class View { kTop, kSide };

Eigen::Vector2d ViewPixel(const RigPictureLayout& layout, View view, const Eigen::Vector3d& p_in_world) {
  return view == View::kTop ? layout.TopViewPixel(p_in_world) : layout.SideViewPixel(p_in_world);
}

void DrawGrid(RasterCanvas& canvas, const RigPictureLayout& layout, View view, const PixelRect& area, double grid_m) {
  const Eigen::Vector2d origin = view == View::kTop ? layout.top_origin_px : layout.side_origin_px;
  const double step = grid_m * layout.px_per_m;
  const auto lines = [&](double origin_px, int lo, int hi, bool vertical) {
    const int first = static_cast<int>(std::ceil((lo - origin_px) / step));
    const int last = static_cast<int>(std::floor((hi - origin_px) / step));
    for (int k = first; k <= last; ++k) {
      const double at = origin_px + k * step;
      if (vertical) {
        canvas.DrawLine({at, static_cast<double>(area.y_px)}, {at, static_cast<double>(area.y_px + area.height_px)}, 1.0,
                        kGrid);
      } else {
        canvas.DrawLine({static_cast<double>(area.x_px), at}, {static_cast<double>(area.x_px + area.width_px), at}, 1.0,
                        kGrid);
      }
    }
  };
  lines(origin.x(), area.x_px, area.x_px + area.width_px, true);
  lines(origin.y(), area.y_px, area.y_px + area.height_px, false);
}

void DrawVolume(RasterCanvas& canvas, const RigPictureLayout& layout, View view, const CapturePictureVolume& volume) {
  const Eigen::Vector2d a = ViewPixel(layout, view, volume.min_m);
  const Eigen::Vector2d b = ViewPixel(layout, view, volume.max_m);
  const Eigen::Vector2d lo = a.cwiseMin(b);
  const Eigen::Vector2d hi = a.cwiseMax(b);
  const PixelRect fill{static_cast<int>(std::lround(lo.x())), static_cast<int>(std::lround(lo.y())),
                       static_cast<int>(std::lround(hi.x() - lo.x())) + 1,
                       static_cast<int>(std::lround(hi.y() - lo.y())) + 1};
  canvas.FillRect(fill, kVolumeFill, 0.5);
  const std::array<Eigen::Vector2d, 4> corners = {lo, Eigen::Vector2d(hi.x(), lo.y()), hi,
                                                  Eigen::Vector2d(lo.x(), hi.y())};
  for (std::size_t i = 0; i < 4; ++i) canvas.DrawLine(corners[i], corners[(i + 1) % 4], 1.5, kVolumeEdge);
}

void DrawWorldAxes(RasterCanvas& canvas, const RigPictureLayout& layout, View view) {
  const Eigen::Vector2d origin = ViewPixel(layout, view, Eigen::Vector3d::Zero());
  struct Axis {
    Eigen::Vector3d direction;
    Rgb colour;
    const char* name;
  };
  const std::array<Axis, 3> axes = {{{Eigen::Vector3d::UnitX(), kAxisX, "x"},
                                     {Eigen::Vector3d::UnitY(), kAxisY, "y"},
                                     {Eigen::Vector3d::UnitZ(), kAxisZ, "z"}}};
  for (const Axis& axis : axes) {
    const Eigen::Vector2d tip = ViewPixel(layout, view, axis.direction);
    if ((tip - origin).norm() < 1.0) continue;  // along the line of sight
    canvas.DrawLine(origin, tip, 3.0, axis.colour);
    const Eigen::Vector2d along = (tip - origin).normalized();
    const Eigen::Vector2d across(-along.y(), along.x());
    canvas.DrawLine(tip, tip - 9.0 * along + 5.0 * across, 3.0, axis.colour);
    canvas.DrawLine(tip, tip - 9.0 * along - 5.0 * across, 3.0, axis.colour);
    const Eigen::Vector2d label = tip + 12.0 * along + 9.0 * across;
    canvas.DrawText(static_cast<int>(std::lround(label.x() - 5.0)), static_cast<int>(std::lround(label.y() - 7.0)),
                    axis.name, axis.colour, 2);
  }
  canvas.FillCircle(origin, 3.5, kInk);
}

void DrawCamera(RasterCanvas& canvas, const RigPictureLayout& layout, View view, const CameraFigure& figure,
                Rgb colour) {
  const Eigen::Vector2d centre = ViewPixel(layout, view, figure.centre);
  std::array<Eigen::Vector2d, 4> corners;
  for (std::size_t i = 0; i < 4; ++i) corners[i] = ViewPixel(layout, view, figure.corners[i]);
  for (std::size_t i = 0; i < 4; ++i) {
    canvas.DrawLine(centre, corners[i], 1.2, colour, 0.8);
    canvas.DrawLine(corners[i], corners[(i + 1) % 4], 1.2, colour, 0.8);
  }
  const Eigen::Vector2d end = ViewPixel(layout, view, figure.axis_end);
  canvas.DrawDashedLine(centre, end, 1.5, 6.0, colour, 0.9);
  if (figure.axis_meets_floor) canvas.StrokeCircle(end, 4.0, 1.5, colour);
}

// Places each camera's name beside its disc, away from the middle of the
// cameras, where it overlaps no other name or disc and stays in the panel;
// the first place tried when none is free.
std::vector<PixelRect> PlaceNames(const std::vector<Eigen::Vector2d>& discs, const std::vector<std::string>& names,
                                  const PixelRect& panel) {
  Eigen::Vector2d middle = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& disc : discs) middle += disc;
  if (!discs.empty()) middle /= static_cast<double>(discs.size());
  std::vector<PixelRect> taken;
  for (const Eigen::Vector2d& disc : discs) {
    taken.push_back({static_cast<int>(disc.x()) - 8, static_cast<int>(disc.y()) - 8, 17, 17});
  }
  std::vector<PixelRect> placed;
  const double kPi = 3.14159265358979323846;
  for (std::size_t i = 0; i < discs.size(); ++i) {
    const PixelRect size = RasterCanvas::TextBox(0, 0, names[i], 2);
    Eigen::Vector2d outward = discs[i] - middle;
    outward = outward.norm() > 1.0 ? outward.normalized() : Eigen::Vector2d(0.0, -1.0);
    const double base = std::atan2(outward.y(), outward.x());
    std::optional<PixelRect> chosen;
    std::optional<PixelRect> first;
    for (const double radius : {14.0, 26.0, 42.0}) {
      for (const double turn : {0.0, 0.6, -0.6, 1.2, -1.2, 1.9, -1.9, kPi}) {
        const Eigen::Vector2d direction(std::cos(base + turn), std::sin(base + turn));
        // The box's side nearest the disc at `radius` from it.
        const Eigen::Vector2d box_centre =
            discs[i] + radius * direction +
            Eigen::Vector2d(direction.x() * 0.5 * size.width_px, direction.y() * 0.5 * size.height_px);
        const PixelRect box{static_cast<int>(std::lround(box_centre.x() - 0.5 * size.width_px)),
                            static_cast<int>(std::lround(box_centre.y() - 0.5 * size.height_px)), size.width_px,
                            size.height_px};
        if (!first) first = box;
        const PixelRect padded{box.x_px - 3, box.y_px - 3, box.width_px + 6, box.height_px + 6};
        bool free = panel.Contains(padded);
        for (std::size_t j = 0; free && j < taken.size(); ++j) free = !taken[j].Overlaps(padded);
        for (std::size_t j = 0; free && j < placed.size(); ++j) free = !placed[j].Overlaps(padded);
        if (free) {
          chosen = box;
          break;
        }
      }
      if (chosen) break;
    }
    placed.push_back(chosen ? *chosen : *first);
  }
  return placed;
}

void DrawRigView(RasterCanvas& canvas, const RigScene& scene, const core::Rig& rig,
                 const std::optional<CapturePictureVolume>& volume, View view) {
  const RigPictureLayout& layout = scene.layout;
  const PixelRect panel = ToPixelRect(view == View::kTop ? layout.top_panel : layout.side_panel);
  const PixelRect area{panel.x_px + 1, panel.y_px + kPanelTitle, panel.width_px - 2, panel.height_px - kPanelTitle - 1};
  canvas.SetClip(area);
  DrawGrid(canvas, layout, view, area, scene.grid_m);
  if (volume) DrawVolume(canvas, layout, view, *volume);
  DrawWorldAxes(canvas, layout, view);
  for (std::size_t i = 0; i < scene.figures.size(); ++i) DrawCamera(canvas, layout, view, scene.figures[i], CameraColour(i));
  std::vector<Eigen::Vector2d> discs;
  std::vector<std::string> names;
  for (std::size_t i = 0; i < scene.figures.size(); ++i) {
    discs.push_back(ViewPixel(layout, view, scene.figures[i].centre));
    names.push_back(rig.cameras[i].name);
  }
  const std::vector<PixelRect> boxes = PlaceNames(discs, names, area);
  for (std::size_t i = 0; i < boxes.size(); ++i) DrawTextWithBackground(canvas, boxes[i], names[i], kInk, 2);
  for (std::size_t i = 0; i < discs.size(); ++i) {
    canvas.FillCircle(discs[i], 7.0, kInk);
    canvas.FillCircle(discs[i], 5.5, CameraColour(i));
  }
  canvas.ResetClip();
  canvas.StrokeRect(panel, kPanelBorder);
  const char* title = view == View::kTop ? "Top view (x right, y up)" : "Side view from -y (x right, z up)";
  canvas.DrawText(panel.x_px + 12, panel.y_px + 10, title, kInk, 2);
  if (rig.cameras.empty()) {
    canvas.DrawText(area.x_px + 12, area.y_px + 8, "no cameras in the rig", kAxisX, 2);
  }
}

void DrawRigFooter(RasterCanvas& canvas, const RigScene& scene, bool with_volume) {
  const RigPictureLayout& layout = scene.layout;
  const int y = layout.top_panel.y_px + layout.top_panel.height_px + 22;
  const int x = kMargin + 4;
  const double bar_px = scene.grid_m * layout.px_per_m;
  canvas.FillRect({x, y + 6, static_cast<int>(std::lround(bar_px)), 5}, kInk);
  canvas.FillRect({x, y, 2, 17}, kInk);
  canvas.FillRect({x + static_cast<int>(std::lround(bar_px)) - 2, y, 2, 17}, kInk);
  const std::string bar_text = MetreText(scene.grid_m) + " (grid " + MetreText(scene.grid_m) + ")";
  int pen = x + static_cast<int>(std::lround(bar_px)) + 12;
  canvas.DrawText(pen, y + 2, bar_text, kInk, 2);
  pen += RasterCanvas::TextBox(0, 0, bar_text, 2).width_px + 40;
  const auto key = [&](Rgb colour, const std::string& text, bool dashed) {
    if (dashed) {
      canvas.DrawDashedLine({pen + 0.0, y + 8.0}, {pen + 30.0, y + 8.0}, 2.0, 6.0, colour);
    } else {
      canvas.DrawLine({pen + 0.0, y + 8.0}, {pen + 30.0, y + 8.0}, 3.0, colour);
    }
    pen += 38;
    canvas.DrawText(pen, y + 2, text, kSoftInk, 2);
    pen += RasterCanvas::TextBox(0, 0, text, 2).width_px + 28;
  };
  key(kAxisX, "x", false);
  key(kAxisY, "y", false);
  key(kAxisZ, "z (1 m)", false);
  key(kSoftInk, "optical axis (o: on the floor)", true);
  if (with_volume) {
    canvas.FillRect({pen, y + 1, 30, 15}, kVolumeFill);
    canvas.StrokeRect({pen, y + 1, 30, 15}, kVolumeEdge);
    pen += 38;
    canvas.DrawText(pen, y + 2, "volume", kSoftInk, 2);
  }
}

// ---- the residual picture --------------------------------------------------

struct ResidualStats {
  std::size_t points = 0;  // finite ones
  double rms_px = 0.0;     // of |residual|
  Eigen::Vector2d mean_px = Eigen::Vector2d::Zero();
};

bool FinitePoint(const CameraResiduals& camera, std::size_t i) {
  return camera.position_px[i].allFinite() && camera.residual_px[i].allFinite();
}

ResidualStats ResidualFigures(const CameraResiduals& camera) {
  ResidualStats stats;
  double sum2 = 0.0;
  for (std::size_t i = 0; i < camera.position_px.size(); ++i) {
    if (!FinitePoint(camera, i)) continue;
    ++stats.points;
    sum2 += camera.residual_px[i].squaredNorm();
    stats.mean_px += camera.residual_px[i];
  }
  if (stats.points > 0) {
    stats.rms_px = std::sqrt(sum2 / static_cast<double>(stats.points));
    stats.mean_px /= static_cast<double>(stats.points);
  }
  return stats;
}

double OverallRms(std::span<const CameraResiduals> cameras) {
  double sum2 = 0.0;
  std::size_t count = 0;
  for (const CameraResiduals& camera : cameras) {
    for (std::size_t i = 0; i < camera.position_px.size(); ++i) {
      if (!FinitePoint(camera, i)) continue;
      sum2 += camera.residual_px[i].squaredNorm();
      ++count;
    }
  }
  return count > 0 ? std::sqrt(sum2 / static_cast<double>(count)) : 0.0;
}

// Green at 0, yellow at half the key, red at its end and beyond.
Rgb ResidualColour(double magnitude_px, double key_max_px) {
  constexpr Rgb kLow{26, 150, 65};
  constexpr Rgb kMid{230, 180, 0};
  constexpr Rgb kHigh{215, 25, 28};
  const double t = std::clamp(magnitude_px / key_max_px, 0.0, 1.0);
  const Rgb& a = t < 0.5 ? kLow : kMid;
  const Rgb& b = t < 0.5 ? kMid : kHigh;
  const double u = t < 0.5 ? 2.0 * t : 2.0 * t - 1.0;
  const auto mix = [u](std::uint8_t p, std::uint8_t q) {
    return static_cast<std::uint8_t>(std::lround(p + u * (static_cast<double>(q) - p)));
  };
  return {mix(a.r, b.r), mix(a.g, b.g), mix(a.b, b.b)};
}

// "+0.00" rather than "-0.00" for a mean that rounds to zero.
std::string SignedText(double value) { return Format("%+.2f", std::abs(value) < 0.005 ? 0.0 : value); }

// The 1-2-5 step nearest `value` > 0 on a log scale.
double NearestNiceStep(double value) {
  const double below = NiceStep(value, false);
  const double above = NiceStep(value, true);
  return std::log(value / below) <= std::log(above / value) ? below : above;
}

std::string ScaleText(double scale) { return Format(scale >= 1.0 ? "%.0f" : "%.2g", scale); }

void DrawResidualPanel(RasterCanvas& canvas, const CameraResiduals& camera, const ResidualPictureLayout& layout,
                       std::size_t index) {
  const ResidualPictureLayout::Panel& panel = layout.panels[index];
  const PixelRect outer = ToPixelRect(panel.panel);
  const PixelRect image = ToPixelRect(panel.image);
  canvas.StrokeRect(outer, kPanelBorder);
  const ResidualStats stats = ResidualFigures(camera);
  const int text_x = outer.x_px + kResidualPanelPad;
  canvas.DrawText(text_x, outer.y_px + 8, camera.camera, kInk, 2);
  const int name_width = RasterCanvas::TextBox(0, 0, camera.camera, 2).width_px;
  if (stats.points > 0) {
    canvas.DrawText(text_x + name_width + 18, outer.y_px + 8, "RMS " + PixelText(stats.rms_px) + " px", kInk, 2);
    canvas.DrawText(text_x, outer.y_px + 30,
                    "n " + std::to_string(stats.points) + "  mean " + SignedText(stats.mean_px.x()) + " " +
                        SignedText(stats.mean_px.y()) + " px",
                    kSoftInk, 2);
  }
  canvas.FillRect(image, {246, 246, 246});
  // Thirds of the image, to judge coverage by.
  for (const double third : {1.0 / 3.0, 2.0 / 3.0}) {
    const double x = image.x_px + third * image.width_px;
    const double y = image.y_px + third * image.height_px;
    canvas.DrawLine({x, static_cast<double>(image.y_px)}, {x, static_cast<double>(image.y_px + image.height_px - 1)},
                    1.0, kGrid);
    canvas.DrawLine({static_cast<double>(image.x_px), y}, {static_cast<double>(image.x_px + image.width_px - 1), y},
                    1.0, kGrid);
  }
  canvas.StrokeRect({image.x_px - 1, image.y_px - 1, image.width_px + 2, image.height_px + 2}, {120, 120, 120});
  const std::string size_text =
      std::to_string(camera.image_size.width_px) + " x " + std::to_string(camera.image_size.height_px) + " px";
  if (stats.points == 0) {
    canvas.DrawText(image.x_px + 10, image.y_px + 10, "no observations", kAxisX, 2);
  }
  // Largest residuals last, on top, where they are seen.
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < camera.position_px.size(); ++i) {
    if (FinitePoint(camera, i)) order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return camera.residual_px[a].squaredNorm() < camera.residual_px[b].squaredNorm();
  });
  canvas.SetClip(image);
  for (const std::size_t i : order) {
    const Eigen::Vector2d at = panel.PicturePixel(camera.position_px[i]);
    const Eigen::Vector2d tip = at + layout.residual_scale * panel.px_per_image_px * camera.residual_px[i];
    canvas.DrawLine(at, tip, 1.0, ResidualColour(camera.residual_px[i].norm(), layout.key_max_px), 0.85);
  }
  for (const std::size_t i : order) {
    const Eigen::Vector2d at = panel.PicturePixel(camera.position_px[i]);
    canvas.FillCircle(at, 1.8, ResidualColour(camera.residual_px[i].norm(), layout.key_max_px));
  }
  canvas.ResetClip();
  const int footer_y = image.y_px + image.height_px + 9;
  canvas.DrawText(image.x_px, footer_y, "lines \u00d7" + ScaleText(layout.residual_scale), kSoftInk, 2);
  const PixelRect size_box = RasterCanvas::TextBox(0, 0, size_text, 2);
  canvas.DrawText(image.x_px + image.width_px - size_box.width_px, footer_y, size_text, kSoftInk, 2);
}

void DrawResidualKey(RasterCanvas& canvas, const ResidualPictureLayout& layout, int y) {
  const int x = kMargin + 4;
  canvas.DrawText(x, y, "|residual|", kInk, 2);
  const int bar_x = x + RasterCanvas::TextBox(0, 0, "|residual|", 2).width_px + 20;
  constexpr int kBarWidth = 320;
  for (int i = 0; i < kBarWidth; ++i) {
    canvas.FillRect({bar_x + i, y - 2, 1, 20}, ResidualColour(layout.key_max_px * i / (kBarWidth - 1.0), layout.key_max_px));
  }
  for (const double fraction : {0.0, 0.5, 1.0}) {
    const int tick_x = bar_x + static_cast<int>(std::lround(fraction * (kBarWidth - 1)));
    canvas.FillRect({tick_x, y + 18, 1, 6}, kInk);
    std::string text = PixelText(fraction * layout.key_max_px);
    if (fraction == 0.0) text = "0";
    if (fraction == 1.0) text += " px or more";
    const PixelRect box = RasterCanvas::TextBox(0, 0, text, 2);
    const int text_x = fraction == 1.0 ? tick_x - 5 : tick_x - box.width_px / 2;
    canvas.DrawText(text_x, y + 28, text, kSoftInk, 2);
  }
  const std::string note = "dot: observation; line: its residual (observed - reprojected) \u00d7" +
                           ScaleText(layout.residual_scale);
  canvas.DrawText(bar_x + kBarWidth + 190, y + 2, note, kSoftInk, 2);
}

void DrawRig(const core::Rig& rig, const std::optional<CapturePictureVolume>& volume,
                    const std::filesystem::path& png) {
  const RigScene scene = LayoutRig(rig, volume);
  RasterCanvas canvas(scene.layout.size.width_px, scene.layout.size.height_px, kWhite);
  const std::string title = "Rig: " + std::to_string(rig.cameras.size()) +
                            (rig.cameras.size() == 1 ? " camera" : " cameras") + ", world frame";
  canvas.DrawText(kMargin, 16, title, kInk, 3);
  DrawRigView(canvas, scene, rig, volume, View::kTop);
  DrawRigView(canvas, scene, rig, volume, View::kSide);
  DrawRigFooter(canvas, scene, volume.has_value());
  io::WriteRgbPng(canvas.Width(), canvas.Height(), canvas.Bytes(), png);
}

ResidualPictureLayout LayoutResiduals(std::span<const CameraResiduals> cameras) {
  ResidualPictureLayout layout;
  double aspect = 0.0;  // the tallest image's height / width
  for (const CameraResiduals& camera : cameras) {
    if (camera.position_px.size() != camera.residual_px.size()) {
      throw core::Error("camera " + camera.camera + ": " + std::to_string(camera.position_px.size()) +
                        " positions but " + std::to_string(camera.residual_px.size()) + " residuals");
    }
    if (camera.image_size.width_px <= 0 || camera.image_size.height_px <= 0) {
      throw core::Error("camera " + camera.camera + ": image size " + std::to_string(camera.image_size.width_px) +
                        " x " + std::to_string(camera.image_size.height_px) + " is not positive");
    }
    aspect = std::max(aspect, static_cast<double>(camera.image_size.height_px) / camera.image_size.width_px);
  }
  const int box_height = static_cast<int>(std::lround(std::clamp(aspect * kImageBoxWidth, 120.0, 480.0)));
  const int panel_width = kImageBoxWidth + 2 * kResidualPanelPad;
  const int panel_height = kResidualPanelTitle + box_height + kResidualPanelFooter;
  const int count = static_cast<int>(cameras.size());
  const int columns = std::clamp(count, 1, kResidualColumns);
  const int rows = std::max(1, (count + columns - 1) / columns);
  layout.size = {2 * kMargin + columns * panel_width + (columns - 1) * kResidualGap,
                 kTitleBand + rows * panel_height + (rows - 1) * kResidualGap + kResidualFooterBand};
  layout.size.width_px = std::max(layout.size.width_px, kResidualMinWidth);
  for (int i = 0; i < count; ++i) {
    const CameraResiduals& camera = cameras[static_cast<std::size_t>(i)];
    ResidualPictureLayout::Panel panel;
    panel.panel = {kMargin + (i % columns) * (panel_width + kResidualGap),
                   kTitleBand + (i / columns) * (panel_height + kResidualGap), panel_width, panel_height};
    panel.px_per_image_px = std::min(static_cast<double>(kImageBoxWidth) / camera.image_size.width_px,
                                     static_cast<double>(box_height) / camera.image_size.height_px);
    const int width = static_cast<int>(std::lround(panel.px_per_image_px * camera.image_size.width_px));
    const int height = static_cast<int>(std::lround(panel.px_per_image_px * camera.image_size.height_px));
    panel.image = {panel.panel.x_px + kResidualPanelPad + (kImageBoxWidth - width) / 2,
                   panel.panel.y_px + kResidualPanelTitle, width, height};
    layout.panels.push_back(panel);
  }
  const double rms = OverallRms(cameras);
  if (rms > 0.0 && !layout.panels.empty()) {
    double smallest_scale = layout.panels.front().px_per_image_px;
    for (const auto& panel : layout.panels) smallest_scale = std::min(smallest_scale, panel.px_per_image_px);
    layout.residual_scale = NearestNiceStep(kLineTargetPx / (rms * smallest_scale));
    layout.key_max_px = NiceStep(3.0 * rms, true);
  }
  return layout;
}

void DrawResiduals(std::span<const CameraResiduals> cameras, const std::filesystem::path& png) {
  const ResidualPictureLayout layout = LayoutResiduals(cameras);
  RasterCanvas canvas(layout.size.width_px, layout.size.height_px, kWhite);
  std::string title = "Reprojection residuals: " + std::to_string(cameras.size()) +
                      (cameras.size() == 1 ? " camera" : " cameras");
  const double rms = OverallRms(cameras);
  if (rms > 0.0) title += ", RMS " + PixelText(rms) + " px";
  canvas.DrawText(kMargin, 16, title, kInk, 3);
  if (cameras.empty()) {
    canvas.DrawText(kMargin, kTitleBand + 10, "no cameras with residuals to show", kAxisX, 2);
  }
  for (std::size_t i = 0; i < cameras.size(); ++i) DrawResidualPanel(canvas, cameras[i], layout, i);
  DrawResidualKey(canvas, layout, layout.size.height_px - kResidualFooterBand + 20);
  io::WriteRgbPng(canvas.Width(), canvas.Height(), canvas.Bytes(), png);
}

}  // namespace pictures_internal

RigPictureLayout LayoutRigPicture(const core::Rig& rig, const std::optional<CapturePictureVolume>& volume) {
  return pictures_internal::LayoutRig(rig, volume).layout;
}

void DrawRigPicture(const core::Rig& rig, const std::optional<CapturePictureVolume>& volume,
                    const std::filesystem::path& png) {
  pictures_internal::DrawRig(rig, volume, png);
}

ResidualPictureLayout LayoutResidualPicture(std::span<const CameraResiduals> cameras) {
  return pictures_internal::LayoutResiduals(cameras);
}

void DrawResidualPicture(std::span<const CameraResiduals> cameras, const std::filesystem::path& png) {
  pictures_internal::DrawResiduals(cameras, png);
}

}  // namespace opticap::calib
