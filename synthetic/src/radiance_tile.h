#pragma once
// The light falling on a rectangle of pixels, sampled S × S per pixel, and
// its integration over pixels through the point-spread function. The marker
// and ghost renderers draw into a tile, then add its pixel signal to the
// image.

#include <vector>

#include "opticap/core/image.h"
#include "opticap/synthetic/seeded_random.h"

namespace opticap::synthetic {

// The Gaussian point-spread function integrated over pixels: the share of a
// subsample's light that pixel q + k receives when the subsample is at
// offset j (0..S-1) inside pixel q. A subsample stands for 1/S² of a pixel,
// so each offset's weights sum to 1/S per axis.
class PsfKernel {
 public:
  PsfKernel(double sigma_px, int supersampling);

  int RadiusPx() const { return radius_px_; }
  int Supersampling() const { return supersampling_; }
  // 2 · RadiusPx() + 1 weights, for k = -RadiusPx() .. RadiusPx().
  const double* Weights(int offset) const { return &weights_[static_cast<std::size_t>(offset) * (2 * radius_px_ + 1)]; }

 private:
  int radius_px_ = 0;
  int supersampling_ = 1;
  std::vector<double> weights_;
};

// Pixels [x0_px, x0_px + width_px) × [y0_px, y0_px + height_px), each
// sampled at S × S subsamples whose centres sit at
// x0_px + (i + 0.5) / S - 0.5 (pixel (0,0)'s centre is (0,0)). Holds
// radiance per subsample, in fractions of full scale.
class RadianceTile {
 public:
  void Reset(int x0_px, int y0_px, int width_px, int height_px, int supersampling);

  int X0Px() const { return x0_px_; }
  int Y0Px() const { return y0_px_; }
  int WidthPx() const { return width_px_; }
  int HeightPx() const { return height_px_; }
  int Supersampling() const { return supersampling_; }
  int SubsampleColumns() const { return width_px_ * supersampling_; }
  int SubsampleRows() const { return height_px_ * supersampling_; }
  // Pixel coordinate of the centre of subsample column i / row i.
  double SubsampleX(int i) const { return x0_px_ + (i + 0.5) / supersampling_ - 0.5; }
  double SubsampleY(int i) const { return y0_px_ + (i + 0.5) / supersampling_ - 0.5; }

  float* Row(int subsample_row) { return &radiance_[static_cast<std::size_t>(subsample_row) * SubsampleColumns()]; }
  const float* Row(int subsample_row) const {
    return &radiance_[static_cast<std::size_t>(subsample_row) * SubsampleColumns()];
  }

 private:
  int x0_px_ = 0;
  int y0_px_ = 0;
  int width_px_ = 0;
  int height_px_ = 0;
  int supersampling_ = 1;
  std::vector<float> radiance_;
};

// Signal per pixel over a rectangle, in fractions of full scale.
struct SignalPatch {
  int x0_px = 0;
  int y0_px = 0;
  int width_px = 0;
  int height_px = 0;
  std::vector<double> signal;  // rows top to bottom
};

// Blurs the tile by the kernel and integrates it over pixels (linear: the
// light is summed before any clipping). The patch covers the tile grown by
// the kernel's radius on every side. `scratch` is reused between calls.
void IntegrateOverPixels(const RadianceTile& tile, const PsfKernel& kernel, std::vector<double>& scratch,
                         SignalPatch& patch);

// The Gaussian point-spread function on the subsample grid: the share of a
// subsample's light that falls on the subsample k cells away, per axis, for
// k = -RadiusSubsamples() .. RadiusSubsamples(). The radius is a whole
// number of pixels, so the blurred tile still covers whole pixels.
class SubsampleKernel {
 public:
  SubsampleKernel(double sigma_px, int supersampling);

  int RadiusPx() const { return radius_px_; }
  int RadiusSubsamples() const { return radius_px_ * supersampling_; }
  int Supersampling() const { return supersampling_; }
  const std::vector<float>& Weights() const { return weights_; }

 private:
  int radius_px_ = 0;
  int supersampling_ = 1;
  std::vector<float> weights_;
};

// As IntegrateOverPixels, but the blurred light is clipped at `clip_level`
// on the subsample grid before it is summed over each pixel: a pixel on
// the edge of a saturated area reads the share of its area that saturates.
void IntegrateOverPixelsClipped(const RadianceTile& tile, const SubsampleKernel& kernel, double clip_level,
                                std::vector<float>& scratch, std::vector<float>& blurred, SignalPatch& patch);

// Adds the patch to the image where they overlap, in grey levels, clipping
// to [0, full scale]. With `random`, each lit pixel gets shot noise
// (Gaussian, standard deviation sqrt(s / full_well_electrons) for signal s)
// and is rounded. Without it the noise-free image stands for the mean of
// noisy ones, whose rounding the noise dithers: after rounding to nearest,
// a few pixels whose values lay near halfway are rounded the other way so
// that the rounding errors of the patch's first moments about its centroid
// cancel (to ~0.1 grey level × pixel), and the rounding moves no centroid.
void AddSignal(const SignalPatch& patch, double full_well_electrons, SeededRandom* random, core::Image& image);

// A cheap approximately normal number (mean 0, standard deviation 1): the
// sum of four 16-bit uniforms from one draw, rescaled (Irwin-Hall; tails
// end at ±3.46).
double FastNormal(SeededRandom& random);

}  // namespace opticap::synthetic
