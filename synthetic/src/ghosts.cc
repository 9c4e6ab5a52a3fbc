#include "opticap/synthetic/ghosts.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>

#include "opticap/core/error.h"
#include "opticap/synthetic/seeded_random.h"
#include "radiance_tile.h"

namespace opticap::synthetic {
namespace {

constexpr std::uint64_t kGhostStream = 0x67686F7374ull;  // "ghost"
constexpr std::uint64_t kStaticStream = 1;
constexpr std::uint64_t kMovingStream = 2;
constexpr int kHarmonics = 3;

GhostSpot DrawSpotSize(const GhostOptions& options, SeededRandom& random) {
  GhostSpot spot;
  spot.radius_px = random.Uniform(options.radius_px_min, options.radius_px_max);
  spot.level = options.level * random.Uniform(0.5, 1.0);
  return spot;
}

// One axis of a moving spot's path: centre + sum of sinusoids whose
// amplitudes add up to at most the room to the nearer edge.
struct Wander {
  double centre = 0.0;
  double amplitude[kHarmonics] = {};
  double period_frames[kHarmonics] = {};
  double phase[kHarmonics] = {};

  double At(std::int64_t frame) const {
    double x = centre;
    for (int k = 0; k < kHarmonics; ++k) {
      x += amplitude[k] * std::sin(2.0 * std::numbers::pi * static_cast<double>(frame) / period_frames[k] + phase[k]);
    }
    return x;
  }
};

Wander DrawWander(double low, double high, double period_frames, SeededRandom& random) {
  Wander wander;
  wander.centre = random.Uniform(low + 0.25 * (high - low), high - 0.25 * (high - low));
  const double room = std::min(wander.centre - low, high - wander.centre);
  double total = 0.0;
  for (int k = 0; k < kHarmonics; ++k) {
    wander.amplitude[k] = random.Uniform(0.2, 1.0);
    total += wander.amplitude[k];
    wander.period_frames[k] = period_frames * random.Uniform(0.5, 2.0);
    wander.phase[k] = random.Uniform(0.0, 2.0 * std::numbers::pi);
  }
  for (double& amplitude : wander.amplitude) amplitude *= room / total;
  return wander;
}

}  // namespace

void GhostOptions::Check() const {
  if (static_per_camera < 0 || moving_per_camera < 0 || static_per_camera > 1000 || moving_per_camera > 1000) {
    throw core::Error("ghost options: spots per camera must be in [0, 1000], got " +
                      std::to_string(static_per_camera) + " static and " + std::to_string(moving_per_camera) +
                      " moving");
  }
  if (!(radius_px_min > 0.0 && radius_px_min <= radius_px_max && radius_px_max <= 100.0)) {
    throw core::Error("ghost options: need 0 < radius_px_min <= radius_px_max <= 100, got " +
                      std::to_string(radius_px_min) + " and " + std::to_string(radius_px_max));
  }
  if (!(level > 0.0 && level <= 100.0)) {
    throw core::Error("ghost options: level = " + std::to_string(level) + " is not in (0, 100]");
  }
  if (!(moving_period_frames >= 1.0 && moving_period_frames <= 1e9)) {
    throw core::Error("ghost options: moving_period_frames = " + std::to_string(moving_period_frames) +
                      " is not in [1, 1e9]");
  }
}

std::vector<GhostSpot> GhostSpotsAt(const GhostOptions& options, int camera_index, core::ImageSize image_size,
                                    std::int64_t frame, std::uint64_t seed) {
  options.Check();
  std::vector<GhostSpot> spots;
  if (!options.enabled) return spots;
  const SeededRandom camera_random = SeededRandom(seed).Fork(kGhostStream).Fork(static_cast<std::uint64_t>(camera_index));
  const double margin = options.radius_px_max + 2.0;
  const double x_low = margin - 0.5;
  const double x_high = image_size.width_px - 0.5 - margin;
  const double y_low = margin - 0.5;
  const double y_high = image_size.height_px - 0.5 - margin;
  if (!(x_low < x_high && y_low < y_high)) return spots;

  SeededRandom static_random = camera_random.Fork(kStaticStream);
  for (int k = 0; k < options.static_per_camera; ++k) {
    GhostSpot spot = DrawSpotSize(options, static_random);
    spot.centre_px = {static_random.Uniform(x_low, x_high), static_random.Uniform(y_low, y_high)};
    spots.push_back(spot);
  }
  SeededRandom moving_random = camera_random.Fork(kMovingStream);
  for (int k = 0; k < options.moving_per_camera; ++k) {
    GhostSpot spot = DrawSpotSize(options, moving_random);
    const Wander x = DrawWander(x_low, x_high, options.moving_period_frames, moving_random);
    const Wander y = DrawWander(y_low, y_high, options.moving_period_frames, moving_random);
    spot.centre_px = {x.At(frame), y.At(frame)};
    spots.push_back(spot);
  }
  return spots;
}

void DrawSpots(std::span<const GhostSpot> spots, const ImagingOptions& options, core::Image& image) {
  options.Check();
  if (image.Empty()) throw core::Error("DrawSpots: the image is empty");
  const int s = options.supersampling;
  const PsfKernel kernel(options.psf_sigma_px, s);
  std::optional<SubsampleKernel> subsample_kernel;
  RadianceTile tile;
  SignalPatch patch;
  std::vector<double> scratch;
  std::vector<float> clip_scratch, blurred;
  for (const GhostSpot& spot : spots) {
    const double plateau = spot.level * options.exposure;
    if (!(plateau > 0.0) || !(spot.radius_px > 0.0)) continue;
    const int x0 = std::max(-kernel.RadiusPx(), static_cast<int>(std::floor(spot.centre_px.x() - spot.radius_px)) - 1);
    const int x1 = std::min(image.Width() + kernel.RadiusPx(),
                            static_cast<int>(std::ceil(spot.centre_px.x() + spot.radius_px)) + 2);
    const int y0 = std::max(-kernel.RadiusPx(), static_cast<int>(std::floor(spot.centre_px.y() - spot.radius_px)) - 1);
    const int y1 = std::min(image.Height() + kernel.RadiusPx(),
                            static_cast<int>(std::ceil(spot.centre_px.y() + spot.radius_px)) + 2);
    if (x0 >= x1 || y0 >= y1) continue;
    tile.Reset(x0, y0, x1 - x0, y1 - y0, s);
    const float level = static_cast<float>(plateau);
    for (int r = 0; r < tile.SubsampleRows(); ++r) {
      const double dy = tile.SubsampleY(r) - spot.centre_px.y();
      float* row = tile.Row(r);
      for (int c = 0; c < tile.SubsampleColumns(); ++c) {
        const double dx = tile.SubsampleX(c) - spot.centre_px.x();
        // The share of the subsample's cell inside the disc, from the signed
        // distance to its edge.
        const double coverage = std::clamp(0.5 + (spot.radius_px - std::hypot(dx, dy)) * s, 0.0, 1.0);
        row[c] = static_cast<float>(coverage) * level;
      }
    }
    if (!options.clip_whole_pixels && plateau > 1.0) {
      if (!subsample_kernel) subsample_kernel.emplace(options.psf_sigma_px, s);
      IntegrateOverPixelsClipped(tile, *subsample_kernel, 1.0, clip_scratch, blurred, patch);
    } else {
      IntegrateOverPixels(tile, kernel, scratch, patch);
    }
    AddSignal(patch, options.full_well_electrons, nullptr, image);
  }
}

}  // namespace opticap::synthetic
