#include "background_noise.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "normal_cdf.h"

namespace opticap::synthetic {
namespace {

constexpr int kQuantileBits = 16;
constexpr std::size_t kQuantiles = std::size_t{1} << kQuantileBits;
constexpr std::size_t kPoolPixels = std::size_t{1} << 17;

// table[i] = the grey level g with CDF(g - 0.5) <= (i + 0.5) / 65536 < CDF(g + 0.5),
// for the level round(mean + sigma · n), clipped to [0, max_level].
template <typename Pixel>
std::vector<Pixel> QuantileTable(double mean, double sigma, int max_level) {
  std::vector<Pixel> table(kQuantiles);
  if (!(sigma > 1e-9)) {
    std::fill(table.begin(), table.end(), static_cast<Pixel>(std::clamp<long>(std::lround(mean), 0, max_level)));
    return table;
  }
  const long low = std::clamp<long>(static_cast<long>(std::floor(mean - 8.0 * sigma)), 0, max_level);
  const long high = std::clamp<long>(static_cast<long>(std::ceil(mean + 8.0 * sigma)), 0, max_level);
  std::size_t index = 0;
  for (long level = low; level <= high && index < kQuantiles; ++level) {
    std::size_t end = kQuantiles;
    if (level < high) {
      const double upper = static_cast<double>(kQuantiles) * StandardNormalCdf((level + 0.5 - mean) / sigma);
      end = std::clamp<std::size_t>(static_cast<std::size_t>(std::llround(upper)), index, kQuantiles);
    }
    std::fill(table.begin() + static_cast<std::ptrdiff_t>(index), table.begin() + static_cast<std::ptrdiff_t>(end),
              static_cast<Pixel>(level));
    index = end;
  }
  return table;
}

template <typename Pixel>
void FillNoisy(double mean, double sigma, int max_level, SeededRandom& random, core::Image& image,
               std::span<Pixel> (core::Image::*row_of)(int)) {
  const std::vector<Pixel> table = QuantileTable<Pixel>(mean, sigma, max_level);
  const std::size_t width = static_cast<std::size_t>(image.Width());
  const std::size_t pool_size = std::max(kPoolPixels, 4 * width);
  std::vector<Pixel> pool(pool_size);
  for (std::size_t i = 0; i < pool_size; i += 4) {
    std::uint64_t bits = random.NextU64();
    const std::size_t end = std::min(pool_size, i + 4);
    for (std::size_t k = i; k < end; ++k, bits >>= kQuantileBits) pool[k] = table[bits & (kQuantiles - 1)];
  }
  const std::uint64_t offsets = pool_size - width + 1;
  for (int y = 0; y < image.Height(); ++y) {
    const std::size_t offset = static_cast<std::size_t>(random.NextU64() % offsets);
    std::memcpy((image.*row_of)(y).data(), pool.data() + offset, width * sizeof(Pixel));
  }
}

}  // namespace

void FillBackground(double background_level, bool noise, double noise_sigma, SeededRandom& random,
                    core::Image& image) {
  const int max_level = core::MaxGreyLevel(image.Format());
  const double mean = background_level * max_level;
  if (image.Format() == core::PixelFormat::kMono16) {
    if (noise) {
      FillNoisy<std::uint16_t>(mean, noise_sigma * max_level, max_level, random, image, &core::Image::Row16);
    } else {
      const auto level = static_cast<std::uint16_t>(std::clamp<long>(std::lround(mean), 0, max_level));
      for (int y = 0; y < image.Height(); ++y) {
        std::span<std::uint16_t> row = image.Row16(y);
        std::fill(row.begin(), row.end(), level);
      }
    }
    return;
  }
  if (noise) {
    FillNoisy<std::uint8_t>(mean, noise_sigma * max_level, max_level, random, image, &core::Image::Row8);
  } else {
    const auto level = static_cast<std::uint8_t>(std::clamp<long>(std::lround(mean), 0, max_level));
    std::span<std::uint8_t> bytes = image.Bytes();
    std::memset(bytes.data(), level, bytes.size());
  }
}

}  // namespace opticap::synthetic
