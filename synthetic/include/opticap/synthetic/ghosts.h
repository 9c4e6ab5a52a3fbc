#pragma once
// Ghost reflections: bright spots in a camera's images that are not
// markers and are not in the truth. Static ones stand for the strobes of
// other cameras and shiny objects in view (fixed per camera for a scene);
// moving ones wander over the image along smooth random paths (a watch, a
// buckle, a reflection off a moving surface). A reconstruction must reject
// them.

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "opticap/core/camera.h"
#include "opticap/core/image.h"
#include "opticap/synthetic/marker_imaging.h"

namespace opticap::synthetic {

struct GhostSpot {
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
  double radius_px = 2.0;
  double level = 0.6;  // plateau, fraction of full scale (before exposure)
};

struct GhostOptions {
  bool enabled = true;
  int static_per_camera = 2;
  int moving_per_camera = 1;
  double radius_px_min = 1.5;
  double radius_px_max = 4.0;
  // The brightest spot's plateau, fraction of full scale; each spot's level
  // is drawn in [0.5, 1] × level.
  double level = 0.6;
  // A moving spot's path is the sum of three sinusoids per axis with
  // periods drawn in [0.5, 2] × this.
  double moving_period_frames = 600.0;

  // Throws core::Error when an option is out of range.
  void Check() const;
};

// The ghost spots of camera `camera_index` at `frame`: the static ones
// first, then the moving ones, all inside the image by at least their
// radius plus 2 px. A function of its arguments alone: the same seed gives
// the same spots, and a static spot keeps its place over the frames.
std::vector<GhostSpot> GhostSpotsAt(const GhostOptions& options, int camera_index, core::ImageSize image_size,
                                    std::int64_t frame, std::uint64_t seed);

// Adds each spot to `image` as an anti-aliased disc of plateau
// level × options.exposure blurred by options' point-spread function and
// clipped at full scale like a marker (marker_imaging.h); spots add to what
// is there. No noise of their own: draw them on an image from
// RenderMarkerImage.
void DrawSpots(std::span<const GhostSpot> spots, const ImagingOptions& options, core::Image& image);

}  // namespace opticap::synthetic
