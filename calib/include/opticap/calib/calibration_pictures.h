#pragma once
// The calibration report's two pictures, written as PNG beside the report
// (`opticap calibrate --report FILE.json`): the rig seen from above and from
// the side, to see where the cameras are and where they point; and each
// camera's reprojection residuals over its image, to see whether they are
// small, random and cover the image, or show a pattern (a poor distortion
// fit bends them radially, a camera bumped after the calibration shifts
// them all one way).
//
// Both pictures are white with a fixed layout; the same input gives the
// same bytes.

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "opticap/core/camera.h"
#include "opticap/core/rig.h"

namespace opticap::calib {

// One camera's image points and their residuals (observed − reprojected),
// both in pixels.
struct CameraResiduals {
  std::string camera;
  core::ImageSize image_size;
  std::vector<Eigen::Vector2d> position_px;  // where each observation is in the image
  std::vector<Eigen::Vector2d> residual_px;  // one per position
};

// A box to draw in the rig picture (e.g. the capture volume or the floor
// area), world frame.
struct CapturePictureVolume {
  Eigen::Vector3d min_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_m = Eigen::Vector3d::Zero();
};

// A rectangle of whole pixels in a picture: columns x_px .. x_px + width_px
// - 1, rows y_px .. y_px + height_px - 1.
struct PictureRect {
  int x_px = 0;
  int y_px = 0;
  int width_px = 0;
  int height_px = 0;
};

// Where the rig picture puts the world: the top view (left panel, world x
// to the right, y up) and the side view (right panel, x to the right, z
// up, seen from −y), both at one scale.
struct RigPictureLayout {
  core::ImageSize size;  // of the whole picture
  PictureRect top_panel;
  PictureRect side_panel;
  double px_per_m = 0.0;
  Eigen::Vector2d top_origin_px = Eigen::Vector2d::Zero();   // world x = y = 0 in the top view
  Eigen::Vector2d side_origin_px = Eigen::Vector2d::Zero();  // world x = z = 0 in the side view

  Eigen::Vector2d TopViewPixel(const Eigen::Vector3d& p_in_world) const {
    return top_origin_px + px_per_m * Eigen::Vector2d(p_in_world.x(), -p_in_world.y());
  }
  Eigen::Vector2d SideViewPixel(const Eigen::Vector3d& p_in_world) const {
    return side_origin_px + px_per_m * Eigen::Vector2d(p_in_world.x(), -p_in_world.z());
  }
};

// The layout DrawRigPicture uses: the scale and origins fit the camera
// centres, their optical axes and frusta, the world axes and the volume into
// the panels. Throws core::Error for a rig or volume with non-finite values.
RigPictureLayout LayoutRigPicture(const core::Rig& rig, const std::optional<CapturePictureVolume>& volume);

// The rig from above and from the side: each camera's centre (a disc in the
// camera's colour), its optical axis (to where it meets the floor z = 0
// when it looks down), a small frustum through its image corners and its
// name; the world axes at the origin (x red, y green, z blue, 1 m long); the
// optional volume box (grey); a metric grid and a scale bar. A rig without
// cameras gives a picture saying so. Errors: core::Error as
// LayoutRigPicture; core::FileError naming `png` when it cannot be written.
void DrawRigPicture(const core::Rig& rig, const std::optional<CapturePictureVolume>& volume,
                    const std::filesystem::path& png);

// Where the residual picture puts each camera: one panel per camera in a
// grid (up to 4 across, in the order given), the camera's image scaled into
// `image` inside its panel.
struct ResidualPictureLayout {
  core::ImageSize size;  // of the whole picture
  struct Panel {
    PictureRect panel;  // the whole panel, title included
    PictureRect image;  // where the camera's image is drawn
    double px_per_image_px = 0.0;

    // Picture pixel of an image pixel (both with (0, 0) the centre of the
    // top-left pixel).
    Eigen::Vector2d PicturePixel(const Eigen::Vector2d& image_px) const {
      return Eigen::Vector2d(image.x_px - 0.5, image.y_px - 0.5) + px_per_image_px * (image_px.array() + 0.5).matrix();
    }
  };
  std::vector<Panel> panels;  // one per camera, in the order given
  // Residuals are drawn as lines this many times their length (in image
  // pixels; one factor for every camera, from 1-2-5 steps, so that the
  // cameras' overall RMS gives a line of about 12 picture pixels).
  double residual_scale = 1.0;
  // Dots are coloured by |residual| from 0 (green) through key_max_px / 2
  // (yellow) to key_max_px and beyond (red); key_max_px is a 1-2-5 step at
  // or above 3 times the overall RMS.
  double key_max_px = 1.0;
};

// Throws core::Error naming the camera when its positions and residuals
// differ in number or its image size is not positive.
ResidualPictureLayout LayoutResidualPicture(std::span<const CameraResiduals> cameras);

// One panel per camera: the image's outline, each observation as a dot
// coloured by its residual's magnitude with a line along its residual scaled
// up (the factor written in the panel), the camera's name, point count, RMS
// and mean residual; a colour key. Points with non-finite values are left
// out of the drawing and the figures. No cameras give a picture saying so.
// Errors: core::Error as LayoutResidualPicture; core::FileError naming `png`
// when it cannot be written.
void DrawResidualPicture(std::span<const CameraResiduals> cameras, const std::filesystem::path& png);

}  // namespace opticap::calib
