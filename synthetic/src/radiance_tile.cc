#include "radiance_tile.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "normal_cdf.h"

namespace opticap::synthetic {
namespace {

template <typename Pixel>
void AddSignalTo(const SignalPatch& patch, double full_well_electrons, SeededRandom* random, int max_level,
                 core::Image& image, std::span<Pixel> (core::Image::*row_of)(int)) {
  const int x_begin = std::max(0, patch.x0_px);
  const int x_end = std::min(image.Width(), patch.x0_px + patch.width_px);
  const int y_begin = std::max(0, patch.y0_px);
  const int y_end = std::min(image.Height(), patch.y0_px + patch.height_px);
  if (x_begin >= x_end || y_begin >= y_end) return;
  if (random != nullptr) {
    // Signals below this many grey levels change nothing (even with their shot noise).
    const double negligible = 0.02 / max_level;
    for (int y = y_begin; y < y_end; ++y) {
      Pixel* row = (image.*row_of)(y).data();
      const double* signal = &patch.signal[static_cast<std::size_t>(y - patch.y0_px) * patch.width_px];
      for (int x = x_begin; x < x_end; ++x) {
        double s = signal[x - patch.x0_px];
        if (s < negligible) continue;
        s += std::sqrt(s / full_well_electrons) * FastNormal(*random);
        const long level = row[x] + std::lround(s * max_level);
        row[x] = static_cast<Pixel>(std::clamp<long>(level, 0, max_level));
      }
    }
    return;
  }
  // Rounding to nearest, then a few pixels whose values lay nearest halfway
  // are rounded the other way, chosen to cancel the rounding error of the
  // patch's first moments about its centroid. Clipped pixels take no part.
  const int width = x_end - x_begin;
  const int height = y_end - y_begin;
  const std::size_t count = static_cast<std::size_t>(width) * height;
  std::vector<long> steps(count);
  std::vector<double> residuals(count, 0.0);  // rounded - wanted, grey levels; 0 when clipped
  double weight = 0.0;
  Eigen::Vector2d moment = Eigen::Vector2d::Zero();
  for (int y = y_begin; y < y_end; ++y) {
    const Pixel* row = (image.*row_of)(y).data();
    const double* signal = &patch.signal[static_cast<std::size_t>(y - patch.y0_px) * patch.width_px];
    for (int x = x_begin; x < x_end; ++x) {
      const std::size_t i = static_cast<std::size_t>(y - y_begin) * width + (x - x_begin);
      const double wanted = signal[x - patch.x0_px] * max_level;
      const double room = static_cast<double>(max_level - row[x]);
      if (wanted >= room - 0.5) {
        steps[i] = static_cast<long>(room);
        continue;
      }
      steps[i] = std::lround(wanted);
      residuals[i] = static_cast<double>(steps[i]) - wanted;
      weight += wanted;
      moment += wanted * Eigen::Vector2d(x, y);
    }
  }
  if (weight > 0.0) {
    const Eigen::Vector2d centre = moment / weight;
    Eigen::Vector2d error = Eigen::Vector2d::Zero();  // sum of residual · (pixel - centre)
    for (std::size_t i = 0; i < count; ++i) {
      error += residuals[i] * (Eigen::Vector2d(x_begin + static_cast<int>(i % width), y_begin + static_cast<int>(i / width)) - centre);
    }
    constexpr int kMaxFlips = 12;
    for (int flip = 0; flip < kMaxFlips; ++flip) {
      double best = error.squaredNorm();
      std::size_t best_index = count;
      for (std::size_t i = 0; i < count; ++i) {
        // Only values within 0.25 of halfway, so no pixel moves by more than 0.75.
        if (std::abs(residuals[i]) < 0.25) continue;
        const double direction = residuals[i] > 0.0 ? -1.0 : 1.0;
        if (steps[i] + direction < 0.0) continue;
        const Eigen::Vector2d offset(x_begin + static_cast<int>(i % width) - centre.x(),
                                     y_begin + static_cast<int>(i / width) - centre.y());
        const double candidate = (error + direction * offset).squaredNorm();
        if (candidate < best) {
          best = candidate;
          best_index = i;
        }
      }
      if (best_index == count || best > 0.98 * error.squaredNorm()) break;
      const double direction = residuals[best_index] > 0.0 ? -1.0 : 1.0;
      steps[best_index] += static_cast<long>(direction);
      residuals[best_index] += direction;
      error += direction * Eigen::Vector2d(x_begin + static_cast<int>(best_index % width) - centre.x(),
                                           y_begin + static_cast<int>(best_index / width) - centre.y());
    }
  }
  for (int y = y_begin; y < y_end; ++y) {
    Pixel* row = (image.*row_of)(y).data();
    for (int x = x_begin; x < x_end; ++x) {
      const long step = steps[static_cast<std::size_t>(y - y_begin) * width + (x - x_begin)];
      row[x] = static_cast<Pixel>(std::clamp<long>(row[x] + step, 0, max_level));
    }
  }
}

}  // namespace

PsfKernel::PsfKernel(double sigma_px, int supersampling)
    : radius_px_(sigma_px > 0.0 ? static_cast<int>(std::ceil(4.0 * sigma_px + 0.5)) : 0),
      supersampling_(supersampling) {
  const int taps = 2 * radius_px_ + 1;
  weights_.assign(static_cast<std::size_t>(supersampling) * taps, 0.0);
  for (int j = 0; j < supersampling; ++j) {
    double* weights = &weights_[static_cast<std::size_t>(j) * taps];
    if (radius_px_ == 0) {
      weights[0] = 1.0 / supersampling;
      continue;
    }
    // Offset of the subsample from its pixel's centre.
    const double offset = (j + 0.5) / supersampling - 0.5;
    double sum = 0.0;
    for (int k = -radius_px_; k <= radius_px_; ++k) {
      const double w =
          StandardNormalCdf((k + 0.5 - offset) / sigma_px) - StandardNormalCdf((k - 0.5 - offset) / sigma_px);
      weights[k + radius_px_] = w;
      sum += w;
    }
    // The cut tails (beyond 4 sigma) go back in, so no light is lost.
    for (int k = 0; k < taps; ++k) weights[k] /= sum * supersampling;
  }
}

void RadianceTile::Reset(int x0_px, int y0_px, int width_px, int height_px, int supersampling) {
  x0_px_ = x0_px;
  y0_px_ = y0_px;
  width_px_ = width_px;
  height_px_ = height_px;
  supersampling_ = supersampling;
  radiance_.assign(static_cast<std::size_t>(SubsampleColumns()) * SubsampleRows(), 0.0f);
}

void IntegrateOverPixels(const RadianceTile& tile, const PsfKernel& kernel, std::vector<double>& scratch,
                         SignalPatch& patch) {
  const int s = tile.Supersampling();
  const int radius = kernel.RadiusPx();
  const int taps = 2 * radius + 1;
  patch.x0_px = tile.X0Px() - radius;
  patch.y0_px = tile.Y0Px() - radius;
  patch.width_px = tile.WidthPx() + 2 * radius;
  patch.height_px = tile.HeightPx() + 2 * radius;
  const int out_width = patch.width_px;
  // Horizontal pass: each subsample row onto the output columns.
  const int rows = tile.SubsampleRows();
  scratch.assign(static_cast<std::size_t>(rows) * out_width, 0.0);
  for (int r = 0; r < rows; ++r) {
    const float* in = tile.Row(r);
    double* out = &scratch[static_cast<std::size_t>(r) * out_width];
    for (int q = 0; q < tile.WidthPx(); ++q) {
      for (int j = 0; j < s; ++j) {
        const double v = in[q * s + j];
        if (v == 0.0) continue;
        const double* weights = kernel.Weights(j);
        double* target = out + q;  // output column of k = -radius
        for (int k = 0; k < taps; ++k) target[k] += v * weights[k];
      }
    }
  }
  // Vertical pass: each blurred subsample row onto the output rows.
  patch.signal.assign(static_cast<std::size_t>(patch.height_px) * out_width, 0.0);
  for (int r = 0; r < rows; ++r) {
    const double* in = &scratch[static_cast<std::size_t>(r) * out_width];
    const double* weights = kernel.Weights(r % s);
    const int q = r / s;
    for (int k = 0; k < taps; ++k) {
      double* out = &patch.signal[static_cast<std::size_t>(q + k) * out_width];
      const double w = weights[k];
      for (int c = 0; c < out_width; ++c) out[c] += w * in[c];
    }
  }
}

SubsampleKernel::SubsampleKernel(double sigma_px, int supersampling)
    : radius_px_(sigma_px > 0.0 ? static_cast<int>(std::ceil(4.0 * sigma_px)) : 0), supersampling_(supersampling) {
  const int radius = RadiusSubsamples();
  weights_.assign(static_cast<std::size_t>(2 * radius + 1), 0.0f);
  if (radius == 0) {
    weights_[0] = 1.0f;
    return;
  }
  // Each weight is the Gaussian's mass over one subsample cell.
  const double sigma = sigma_px * supersampling;
  double sum = 0.0;
  std::vector<double> weights(weights_.size());
  for (int k = -radius; k <= radius; ++k) {
    weights[k + radius] = StandardNormalCdf((k + 0.5) / sigma) - StandardNormalCdf((k - 0.5) / sigma);
    sum += weights[k + radius];
  }
  for (std::size_t k = 0; k < weights.size(); ++k) weights_[k] = static_cast<float>(weights[k] / sum);
}

void IntegrateOverPixelsClipped(const RadianceTile& tile, const SubsampleKernel& kernel, double clip_level,
                                std::vector<float>& scratch, std::vector<float>& blurred, SignalPatch& patch) {
  const int s = tile.Supersampling();
  const int radius = kernel.RadiusSubsamples();
  const int taps = 2 * radius + 1;
  const float* weights = kernel.Weights().data();
  const int rows = tile.SubsampleRows();
  const int columns = tile.SubsampleColumns();
  const int out_columns = columns + 2 * radius;
  const int out_rows = rows + 2 * radius;
  // Horizontal pass: out column c gathers tile columns c - 2 radius .. c.
  scratch.assign(static_cast<std::size_t>(rows) * out_columns, 0.0f);
  for (int r = 0; r < rows; ++r) {
    const float* in = tile.Row(r);
    float* out = &scratch[static_cast<std::size_t>(r) * out_columns];
    for (int c = 0; c < columns; ++c) {
      const float v = in[c];
      if (v == 0.0f) continue;
      float* target = out + c;
      for (int k = 0; k < taps; ++k) target[k] += v * weights[k];
    }
  }
  // Vertical pass.
  blurred.assign(static_cast<std::size_t>(out_rows) * out_columns, 0.0f);
  for (int r = 0; r < rows; ++r) {
    const float* in = &scratch[static_cast<std::size_t>(r) * out_columns];
    for (int k = 0; k < taps; ++k) {
      float* out = &blurred[static_cast<std::size_t>(r + k) * out_columns];
      const float w = weights[k];
      for (int c = 0; c < out_columns; ++c) out[c] += w * in[c];
    }
  }
  // Clip, then sum the S × S subsamples of each pixel.
  const float clip = static_cast<float>(clip_level);
  patch.x0_px = tile.X0Px() - kernel.RadiusPx();
  patch.y0_px = tile.Y0Px() - kernel.RadiusPx();
  patch.width_px = out_columns / s;
  patch.height_px = out_rows / s;
  patch.signal.assign(static_cast<std::size_t>(patch.width_px) * patch.height_px, 0.0);
  const double area = 1.0 / (static_cast<double>(s) * s);
  for (int r = 0; r < out_rows; ++r) {
    const float* in = &blurred[static_cast<std::size_t>(r) * out_columns];
    double* out = &patch.signal[static_cast<std::size_t>(r / s) * patch.width_px];
    for (int c = 0; c < out_columns; ++c) out[c / s] += std::min(in[c], clip) * area;
  }
}

void AddSignal(const SignalPatch& patch, double full_well_electrons, SeededRandom* random, core::Image& image) {
  if (image.Format() == core::PixelFormat::kMono16) {
    AddSignalTo<std::uint16_t>(patch, full_well_electrons, random, 65535, image, &core::Image::Row16);
  } else {
    AddSignalTo<std::uint8_t>(patch, full_well_electrons, random, 255, image, &core::Image::Row8);
  }
}

double FastNormal(SeededRandom& random) {
  const std::uint64_t bits = random.NextU64();
  const double sum = static_cast<double>((bits & 0xFFFF) + ((bits >> 16) & 0xFFFF) + ((bits >> 32) & 0xFFFF) +
                                         (bits >> 48)) +
                     2.0;  // each 16-bit value u stands for (u + 0.5) / 65536
  // Four uniforms on (0, 1): mean 2, variance 1/3.
  return (sum / 65536.0 - 2.0) * 1.7320508075688772;
}

}  // namespace opticap::synthetic
