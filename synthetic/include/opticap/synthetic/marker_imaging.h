#pragma once
// Images of retro-reflective marker spheres as an infrared mocap camera sees
// them, with exact ground truth for their centres. See
// docs/synthetic.md for the model and its measured accuracy.
//
// A sphere of radius r at distance d from the camera centre is seen as the
// cone of rays within asin(r / d) of the direction to its centre. Its image
// in normalised (undistorted) coordinates is the ellipse where that cone
// meets the z = 1 plane; the lens distortion then bends the ellipse. The
// renderer covers each pixel by that true image (S × S subsamples per pixel,
// each an edge-filtered area sample), blurs it with a Gaussian point-spread
// function integrated over the pixel, scales it by the marker's plateau
// level, and adds it to a noisy dark background, clipping at full scale.

#include <span>

#include <Eigen/Core>

#include "opticap/core/camera.h"
#include "opticap/core/image.h"
#include "opticap/synthetic/seeded_random.h"

namespace opticap::synthetic {

struct MarkerSphere {
  Eigen::Vector3d p_in_world = Eigen::Vector3d::Zero();
  double radius_m = 0.007;
  double reflectivity = 1.0;  // multiplies the plateau level; 1 for a fresh marker
};

struct ImagingOptions {
  core::PixelFormat format = core::PixelFormat::kMono8;
  // Gaussian point-spread function (lens blur and pixel crosstalk), in
  // pixels; 0 = none (each pixel integrates exactly the light on its area).
  double psf_sigma_px = 0.5;
  // A marker's plateau level at reference_distance_m, as a fraction of full scale.
  double peak_level = 0.8;
  double reference_distance_m = 4.0;
  // Plateau ∝ (reference_distance_m / distance)², as for a retro-reflector lit
  // by the ring of strobes around the lens.
  bool distance_falloff = true;
  double background_level = 0.02;  // dark level, fraction of full scale
  bool noise = true;
  // Read noise: Gaussian with this standard deviation (fraction of full scale),
  // on every pixel.
  double noise_sigma = 0.006;
  // Shot noise on the marker signal s (fraction of full scale): Gaussian with
  // standard deviation sqrt(s / full_well_electrons), i.e. Poisson noise of
  // s · full_well_electrons photo-electrons.
  double full_well_electrons = 10000.0;
  // Multiplies every marker's signal (not the background); saturation clips
  // at full scale, so a hot marker is a flat-topped blob.
  double exposure = 1.0;
  // Where saturation clips. By default the light is clipped at full scale on
  // the subsample grid, before it is summed over each pixel, so a pixel on
  // the edge of a saturated area reads the share of its area that
  // saturates and a hot marker's centroid stays unbiased. With true, whole
  // pixels are clipped after integration, as in a sensor whose pixels have
  // no structure: the sharp edge this leaves pulls hot markers' centroids
  // towards pixel centres by up to 0.08 px (docs/synthetic.md).
  bool clip_whole_pixels = false;
  // Subsamples per pixel along each axis. Each subsample is an area sample
  // (the fraction of its own cell inside the sphere's image, from the signed
  // distance to the image's edge), so 4 keeps noise-free centroids within
  // 0.006 px of SphereImageCentroidPx on blobs 2–14 px across (0.009 px
  // when saturated).
  int supersampling = 4;
  // The camera's own threshold, as mocap cameras apply it before sending a
  // frame (Vicon's and OptiTrack's thresholded greyscale modes): pixels
  // below this fraction of full scale are sent as 0, those at or above it
  // unchanged. 0 sends the raw sensor image, noise and all.
  double camera_threshold = 0.0;

  // Throws core::Error when an option is out of range.
  void Check() const;
};

// Renders the background, its noise and the markers seen by `camera` into
// `image`, which is reallocated only when its size or format differs from
// the camera's image size and options.format. `visible[i]` says whether
// markers[i] is drawn (the caller leaves out occluded ones; see
// visibility.h); an empty `visible` draws every marker. Where markers
// overlap in the image the nearer one hides the farther one. Markers that
// are behind the camera, reach behind its centre plane or hold it inside are
// skipped. Only the pixels near each marker's image are touched besides the
// background fill. The noise is drawn from `random` alone: the same seed
// gives byte-identical images.
void RenderMarkerImage(const core::Camera& camera, std::span<const MarkerSphere> markers,
                       std::span<const bool> visible, const ImagingOptions& options, SeededRandom& random,
                       core::Image& image);

// Sets the pixels below options.camera_threshold to 0 (nothing when the
// threshold is 0); applied to a finished frame, ghosts included.
void ApplyCameraThreshold(const ImagingOptions& options, core::Image& image);

// The centre of the marker's image as the detector should measure it: the
// area centroid, in pixels, of the sphere's image (the ellipse of its
// tangent cone in normalised coordinates, mapped through the distortion),
// which is the intensity-weighted centroid of the rendered blob without
// noise. It lies farther from the principal point than the projection of
// the sphere centre (Camera::ProjectToPixel, what truth files hold) by the
// perspective bias f · tanθ · sin²α / (cos²θ − sin²α) for a sphere at angle
// θ off the optical axis seen under half-angle α, without distortion: in
// the corners of a 1280 × 1024 image with f = 1000 px, 0.017 px for a 7 mm
// radius marker 2 m away (0.032 px at 9.5 mm). Computed by Gauss-Legendre ×
// trapezoidal quadrature over the ellipse (converged to 1e-11 px). Throws
// core::Error when the sphere is not wholly in front of the camera.
Eigen::Vector2d SphereImageCentroidPx(const core::Camera& camera, const MarkerSphere& marker);

// The apparent diameter of the marker's image: that of the circle with the
// same area in pixels, 2 · sqrt(area / π). Throws like SphereImageCentroidPx.
double SphereImageDiameterPx(const core::Camera& camera, const MarkerSphere& marker);

}  // namespace opticap::synthetic
