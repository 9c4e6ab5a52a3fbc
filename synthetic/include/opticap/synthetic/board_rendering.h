#pragma once
// Images of a calibration board (AprilGrid, chessboard or ChArUco) as a camera of the
// rig sees it, lens distortion included, and the exact pixels of its corners.
//
// Rendering model (docs/synthetic.md): a pixel is the exact mean
// of the printed pattern over its square (a box filter). The exact
// undistorted rays through the pixel's four corners meet the board plane in a
// convex patch (its sides taken as straight: the lens bends them by less than
// 1e-3 px over one pixel), and polygon clipping gives the parts of that patch
// on ink, on paper and off the sheet. Only where the board's horizon crosses
// a pixel are supersampling² subsamples averaged instead. Then a Gaussian
// blur (the lens's point spread), Gaussian noise, and rounding to the pixel
// format.

#include <limits>
#include <vector>

#include <Eigen/Core>

#include "opticap/core/calibration_board.h"
#include "opticap/core/camera.h"
#include "opticap/core/image.h"
#include "opticap/core/rigid3.h"
#include "opticap/synthetic/seeded_random.h"

namespace opticap::synthetic {

struct BoardImagingOptions {
  core::PixelFormat format = core::PixelFormat::kMono8;
  // Grey levels as fractions of full scale: white paper, black ink, and
  // whatever is behind the board. The board's back, where a camera sees it
  // from behind, is halfway between white and black.
  double white_level = 0.85;
  double black_level = 0.08;
  double background_level = 0.25;
  // Subsamples per pixel along each axis, 1..16, for the pixels the
  // board's horizon crosses (every other pixel is exact).
  int supersampling = 3;
  double psf_sigma_px = 0.5;   // Gaussian blur; 0: none
  bool noise = true;
  double noise_sigma = 0.01;   // fraction of full scale, per pixel

  // Throws core::Error naming the first option out of range (levels in
  // [0, 1] with black below white, supersampling in 1..16, sigmas >= 0).
  void Check() const;
};

// Renders the printed side of `board` at world_from_board as `camera` sees
// it into `image` (resized to the camera's image size and the options'
// format). Draws noise from `random` only when options.noise; the same
// inputs and generator state give byte-identical images. Throws core::Error
// when the options or the board fail their Check or the camera has a
// non-positive image size or focal length.
void RenderBoardImage(const core::Camera& camera, const core::CalibrationBoard& board,
                      const core::Rigid3& world_from_board, const BoardImagingOptions& options, SeededRandom& random,
                      core::Image& image);

// A corner's true pixel, OpenCV's convention (the centre of the top-left
// pixel is (0, 0)).
struct ProjectedCorner {
  int tag_id = -1;
  int corner = 0;
  // NaN when the corner is not in front of the camera.
  Eigen::Vector2d uv_px{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  // In front of the camera, at least kCornerImageMargin_px inside the image,
  // on the side of the board the camera sees printed (the camera centre has
  // z > 0 in the board frame), and where the lens maps it one to one.
  bool visible = false;
};

// How far inside the image border a visible corner lies: a detector needs
// some pixels around a corner to locate it.
inline constexpr double kCornerImageMargin_px = 3.0;

// Every corner of board.Corners(), in that order.
std::vector<ProjectedCorner> ProjectBoardCorners(const core::Camera& camera, const core::CalibrationBoard& board,
                                                 const core::Rigid3& world_from_board);

}  // namespace opticap::synthetic
