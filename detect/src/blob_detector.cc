#include "opticap/detect/blob_detector.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "opticap/core/error.h"

namespace opticap::detect {
namespace {

// Blobs rounder than this are not tested for two peaks; nor are blobs of
// fewer pixels than kMergeTestMinArea (too small to hold two markers).
constexpr double kMergeTestRoundness = 0.8;
constexpr int kMergeTestMinArea = 8;
// Two peaks along the major axis mean two markers when the lower one holds
// at least kSecondPeakFraction of the higher one and the profile between
// them falls to kValleyFraction of the lower one.
constexpr double kSecondPeakFraction = 0.2;
constexpr double kValleyFraction = 0.7;
// The background estimate samples every kSampleStepY-th row, every
// kSampleStepX-th pixel.
constexpr int kSampleStepY = 16;
constexpr int kSampleStepX = 4;

// Pixels [x0, x1) of row y at or above the threshold.
struct Run {
  int y = 0;
  int x0 = 0;
  int x1 = 0;
};

// The first x in [x, x_end) with row[x] >= level, or x_end. level >= 1.
int SkipBelow(const std::uint8_t* row, int x, int x_end, int level) {
#if defined(__SSE2__)
  const __m128i below = _mm_set1_epi8(static_cast<char>(level - 1));
  const __m128i zero = _mm_setzero_si128();
  while (x + 64 <= x_end) {
    const auto* p = reinterpret_cast<const __m128i*>(row + x);
    // A byte of v - (level - 1), saturated, is non-zero where v >= level.
    const __m128i a = _mm_or_si128(_mm_subs_epu8(_mm_loadu_si128(p), below),
                                   _mm_subs_epu8(_mm_loadu_si128(p + 1), below));
    const __m128i b = _mm_or_si128(_mm_subs_epu8(_mm_loadu_si128(p + 2), below),
                                   _mm_subs_epu8(_mm_loadu_si128(p + 3), below));
    if (_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_or_si128(a, b), zero)) != 0xFFFF) break;
    x += 64;
  }
#endif
  while (x < x_end && row[x] < level) ++x;
  return x;
}

int SkipBelow(const std::uint16_t* row, int x, int x_end, int level) {
#if defined(__SSE2__)
  const __m128i below = _mm_set1_epi16(static_cast<short>(static_cast<std::uint16_t>(level - 1)));
  const __m128i zero = _mm_setzero_si128();
  while (x + 32 <= x_end) {
    const auto* p = reinterpret_cast<const __m128i*>(row + x);
    const __m128i a = _mm_or_si128(_mm_subs_epu16(_mm_loadu_si128(p), below),
                                   _mm_subs_epu16(_mm_loadu_si128(p + 1), below));
    const __m128i b = _mm_or_si128(_mm_subs_epu16(_mm_loadu_si128(p + 2), below),
                                   _mm_subs_epu16(_mm_loadu_si128(p + 3), below));
    if (_mm_movemask_epi8(_mm_cmpeq_epi16(_mm_or_si128(a, b), zero)) != 0xFFFF) break;
    x += 32;
  }
#endif
  while (x < x_end && row[x] < level) ++x;
  return x;
}

// Appends the runs of row[x_begin, x_end) at or above `level`, joining a run
// that continues the last one of the same row (across a tile boundary).
template <typename Pixel>
void AppendRuns(const Pixel* row, int x_begin, int x_end, int level, int y, std::vector<Run>& runs) {
  int x = x_begin;
  while (x < x_end) {
    x = SkipBelow(row, x, x_end, level);
    if (x == x_end) break;
    const int start = x;
    while (x < x_end && row[x] >= level) ++x;
    if (!runs.empty() && runs.back().y == y && runs.back().x1 == start) {
      runs.back().x1 = x;
    } else {
      runs.push_back({y, start, x});
    }
  }
}

int FindRoot(std::vector<int>& parent, int i) {
  while (parent[static_cast<std::size_t>(i)] != i) {
    const int grandparent = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    parent[static_cast<std::size_t>(i)] = grandparent;
    i = grandparent;
  }
  return i;
}

// The lower index becomes the root, so a component's root is its first run
// in raster order.
void Unite(std::vector<int>& parent, int a, int b) {
  a = FindRoot(parent, a);
  b = FindRoot(parent, b);
  if (a == b) return;
  if (a < b) {
    parent[static_cast<std::size_t>(b)] = a;
  } else {
    parent[static_cast<std::size_t>(a)] = b;
  }
}

// A robust dark level of integer samples: the mean of those within a few
// deviations (from the median absolute deviation) of their median, so that
// the level is not rounded to a grey level and blobs do not pull it.
double RobustLevel(std::vector<int>& samples) {
  if (samples.empty()) return 0.0;
  const std::size_t middle = samples.size() / 2;
  std::nth_element(samples.begin(), samples.begin() + static_cast<std::ptrdiff_t>(middle), samples.end());
  const int median = samples[middle];
  std::vector<int> deviations(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) deviations[i] = std::abs(samples[i] - median);
  std::nth_element(deviations.begin(), deviations.begin() + static_cast<std::ptrdiff_t>(middle), deviations.end());
  const double half_width = std::max(3.0, 5.0 * 1.4826 * deviations[middle]);
  double sum = 0.0;
  int count = 0;
  for (const int v : samples) {
    if (std::abs(v - median) <= half_width) {
      sum += v;
      ++count;
    }
  }
  return count > 0 ? sum / count : median;
}

// Where each pixel's threshold and dark level come from.
struct Background {
  int tile_px = 0;        // 0: one level for the whole image
  int tiles_x = 1;
  std::vector<double> level;  // dark level per tile (grey levels), rows of tiles
  std::vector<int> threshold; // threshold per tile (grey levels)

  double LevelAt(int x, int y) const { return level[Tile(x, y)]; }
  int ThresholdAt(int x, int y) const { return threshold[Tile(x, y)]; }
  std::size_t Tile(int x, int y) const {
    if (tile_px == 0) return 0;
    return static_cast<std::size_t>((y / tile_px) * tiles_x + x / tile_px);
  }
};

int ThresholdLevel(double background, double height, int max_grey) {
  // The smallest grey level at or above background + height (fractions of
  // full scale already in grey levels); at least 1 so that black is never
  // foreground.
  const double level = std::ceil(background + height - 1e-9);
  return static_cast<int>(std::clamp(level, 1.0, static_cast<double>(max_grey) + 1.0));
}

Background EstimateBackground(const core::Image& image, const BlobDetectorOptions& options) {
  const int max_grey = core::MaxGreyLevel(image.Format());
  const int width = image.Width();
  const int height = image.Height();
  Background background;
  std::vector<int> samples;
  if (options.threshold_mode == ThresholdMode::kFixed) {
    double dark = options.background_level * max_grey;
    if (options.background_level < 0.0) {
      for (int y = kSampleStepY / 2 % height; y < height; y += kSampleStepY) {
        for (int x = 0; x < width; x += kSampleStepX) samples.push_back(image.At(x, y));
      }
      dark = RobustLevel(samples);
    }
    background.level = {dark};
    background.threshold = {ThresholdLevel(0.0, options.threshold * max_grey, max_grey)};
    return background;
  }
  const int tile = options.background_tile_px;
  background.tile_px = tile;
  background.tiles_x = (width + tile - 1) / tile;
  const int tiles_y = (height + tile - 1) / tile;
  // Every other pixel of every other row of each tile.
  const int step = tile >= 8 ? 2 : 1;
  std::vector<double> median(static_cast<std::size_t>(background.tiles_x * tiles_y));
  for (int ty = 0; ty < tiles_y; ++ty) {
    for (int tx = 0; tx < background.tiles_x; ++tx) {
      samples.clear();
      const int y_end = std::min(height, (ty + 1) * tile);
      const int x_end = std::min(width, (tx + 1) * tile);
      for (int y = ty * tile; y < y_end; y += step) {
        for (int x = tx * tile; x < x_end; x += step) samples.push_back(image.At(x, y));
      }
      median[static_cast<std::size_t>(ty * background.tiles_x + tx)] = RobustLevel(samples);
    }
  }
  // The lowest level of each tile's 3 × 3 neighbourhood, so that a tile
  // covered by a blob takes its neighbours' background.
  background.level.resize(median.size());
  background.threshold.resize(median.size());
  for (int ty = 0; ty < tiles_y; ++ty) {
    for (int tx = 0; tx < background.tiles_x; ++tx) {
      double lowest = median[static_cast<std::size_t>(ty * background.tiles_x + tx)];
      for (int ny = std::max(0, ty - 1); ny <= std::min(tiles_y - 1, ty + 1); ++ny) {
        for (int nx = std::max(0, tx - 1); nx <= std::min(background.tiles_x - 1, tx + 1); ++nx) {
          lowest = std::min(lowest, median[static_cast<std::size_t>(ny * background.tiles_x + nx)]);
        }
      }
      const std::size_t i = static_cast<std::size_t>(ty * background.tiles_x + tx);
      background.level[i] = lowest;
      background.threshold[i] = ThresholdLevel(lowest, options.threshold * max_grey, max_grey);
    }
  }
  return background;
}

template <typename Pixel>
const Pixel* RowPointer(const core::Image& image, int y);
template <>
const std::uint8_t* RowPointer<std::uint8_t>(const core::Image& image, int y) {
  return image.Row8(y).data();
}
template <>
const std::uint16_t* RowPointer<std::uint16_t>(const core::Image& image, int y) {
  return image.Row16(y).data();
}

// All runs of the image in raster order; row_begin[y] is the first run of
// row y (row_begin has height + 1 entries).
template <typename Pixel>
void FindRuns(const core::Image& image, const Background& background, std::vector<Run>& runs,
              std::vector<int>& row_begin) {
  const int width = image.Width();
  const int height = image.Height();
  const int max_grey = core::MaxGreyLevel(image.Format());
  row_begin.assign(static_cast<std::size_t>(height) + 1, 0);
  for (int y = 0; y < height; ++y) {
    row_begin[static_cast<std::size_t>(y)] = static_cast<int>(runs.size());
    const Pixel* row = RowPointer<Pixel>(image, y);
    if (background.tile_px == 0) {
      const int level = background.threshold[0];
      if (level <= max_grey) AppendRuns(row, 0, width, level, y, runs);
      continue;
    }
    for (int x0 = 0; x0 < width; x0 += background.tile_px) {
      const int level = background.ThresholdAt(x0, y);
      if (level <= max_grey) AppendRuns(row, x0, std::min(width, x0 + background.tile_px), level, y, runs);
    }
  }
  row_begin[static_cast<std::size_t>(height)] = static_cast<int>(runs.size());
}

// 8-connected runs of consecutive rows into one component.
void LinkRuns(const std::vector<Run>& runs, const std::vector<int>& row_begin, std::vector<int>& parent) {
  parent.resize(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) parent[i] = static_cast<int>(i);
  const int height = static_cast<int>(row_begin.size()) - 1;
  for (int y = 1; y < height; ++y) {
    int above = row_begin[static_cast<std::size_t>(y - 1)];
    const int above_end = row_begin[static_cast<std::size_t>(y)];
    const int end = row_begin[static_cast<std::size_t>(y + 1)];
    for (int i = above_end; i < end && above < above_end; ++i) {
      const Run& run = runs[static_cast<std::size_t>(i)];
      // Runs above that end left of this run's left neighbour touch no later run.
      while (above < above_end && runs[static_cast<std::size_t>(above)].x1 < run.x0) ++above;
      for (int k = above; k < above_end && runs[static_cast<std::size_t>(k)].x0 <= run.x1; ++k) {
        Unite(parent, k, i);
      }
    }
  }
}

// A pixel weighed into a blob's centroid.
struct WeightedPixel {
  int x = 0;  // relative to the blob's window origin
  int y = 0;
  double weight = 0.0;
  bool in_blob = false;  // above the threshold (else in the ring)
};

struct BlobMoments {
  int area = 0;  // pixels above the threshold
  double weight = 0.0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
};

// Moments of the pixels for which keep(pixel) holds; unit weights on the
// blob's pixels when the weights sum to nothing (a dark level at or above
// the blob's grey levels).
template <typename Keep>
BlobMoments Moments(const std::vector<WeightedPixel>& pixels, Keep keep) {
  BlobMoments moments;
  for (int pass = 0; pass < 2; ++pass) {
    double sw = 0.0;
    double swx = 0.0;
    double swy = 0.0;
    double swxx = 0.0;
    double swyy = 0.0;
    double swxy = 0.0;
    int area = 0;
    for (const WeightedPixel& pixel : pixels) {
      if (!keep(pixel)) continue;
      if (pixel.in_blob) ++area;
      const double w = pass == 0 ? pixel.weight : (pixel.in_blob ? 1.0 : 0.0);
      const double x = pixel.x;
      const double y = pixel.y;
      sw += w;
      swx += w * x;
      swy += w * y;
      swxx += w * x * x;
      swyy += w * y * y;
      swxy += w * x * y;
    }
    moments.area = area;
    if (sw <= 0.0 && pass == 0) continue;
    if (sw <= 0.0) return moments;
    moments.weight = pass == 0 ? sw : 0.0;
    moments.mean = {swx / sw, swy / sw};
    // Each pixel is a unit square: its own variance 1/12 along each axis.
    const double sxx = swxx / sw - moments.mean.x() * moments.mean.x() + 1.0 / 12.0;
    const double syy = swyy / sw - moments.mean.y() * moments.mean.y() + 1.0 / 12.0;
    const double sxy = swxy / sw - moments.mean.x() * moments.mean.y();
    moments.covariance << sxx, sxy, sxy, syy;
    return moments;
  }
  return moments;
}

// Minor / major axis ratio and the major axis direction.
double Roundness(const Eigen::Matrix2d& covariance, Eigen::Vector2d* major_axis) {
  const double a = covariance(0, 0);
  const double b = covariance(0, 1);
  const double c = covariance(1, 1);
  const double half_trace = 0.5 * (a + c);
  const double root = std::sqrt(0.25 * (a - c) * (a - c) + b * b);
  const double major = half_trace + root;
  const double minor = std::max(0.0, half_trace - root);
  const double angle = 0.5 * std::atan2(2.0 * b, a - c);
  *major_axis = {std::cos(angle), std::sin(angle)};
  return major > 0.0 ? std::sqrt(minor / major) : 1.0;
}

// Where two touching markers part along the major axis: the position (along
// `axis` from `mean`) of the lowest point of the weight profile between its
// two peaks, or nothing when the profile has one peak.
std::optional<double> FindValley(const std::vector<WeightedPixel>& pixels, const Eigen::Vector2d& mean,
                                 const Eigen::Vector2d& axis) {
  double t_min = 0.0;
  double t_max = 0.0;
  for (const WeightedPixel& pixel : pixels) {
    const double t = (Eigen::Vector2d(pixel.x, pixel.y) - mean).dot(axis);
    t_min = std::min(t_min, t);
    t_max = std::max(t_max, t);
  }
  const int bins = static_cast<int>(std::floor(t_max - t_min)) + 2;
  std::vector<double> profile(static_cast<std::size_t>(bins), 0.0);
  // Each pixel spread linearly over the two nearest bins (1 px apart), so
  // that a diagonal axis does not alias the profile.
  for (const WeightedPixel& pixel : pixels) {
    const double u = (Eigen::Vector2d(pixel.x, pixel.y) - mean).dot(axis) - t_min;
    const int k = std::min(bins - 2, static_cast<int>(std::floor(u)));
    const double f = u - k;
    profile[static_cast<std::size_t>(k)] += (1.0 - f) * pixel.weight;
    profile[static_cast<std::size_t>(k + 1)] += f * pixel.weight;
  }
  const int peak = static_cast<int>(std::max_element(profile.begin(), profile.end()) - profile.begin());
  const double peak_weight = profile[static_cast<std::size_t>(peak)];
  if (peak_weight <= 0.0) return std::nullopt;
  int best_valley = -1;
  double best_second = 0.0;
  for (int k = 0; k < bins; ++k) {
    if (std::abs(k - peak) < 2) continue;
    const double second = profile[static_cast<std::size_t>(k)];
    if (second < kSecondPeakFraction * peak_weight || second <= best_second) continue;
    const int lo = std::min(k, peak) + 1;
    const int hi = std::max(k, peak);
    const int valley = static_cast<int>(std::min_element(profile.begin() + lo, profile.begin() + hi) - profile.begin());
    if (profile[static_cast<std::size_t>(valley)] <= kValleyFraction * second) {
      best_second = second;
      best_valley = valley;
    }
  }
  if (best_valley < 0) return std::nullopt;
  return t_min + best_valley;
}

core::Centroid MakeCentroid(const BlobMoments& moments, int origin_x, int origin_y, bool merged) {
  core::Centroid centroid;
  centroid.position_px = moments.mean + Eigen::Vector2d(origin_x, origin_y);
  centroid.diameter_px = 2.0 * std::sqrt(moments.area / std::numbers::pi);
  centroid.intensity = moments.weight;
  Eigen::Vector2d axis;
  centroid.roundness = Roundness(moments.covariance, &axis);
  centroid.merged = merged;
  return centroid;
}

// Reusable buffers of one DetectBlobs call.
struct Workspace {
  std::vector<Run> runs;
  std::vector<int> row_begin;
  std::vector<int> parent;
  std::vector<int> component_of_run;
  std::vector<int> component_begin;  // component c's runs: order[begin[c], begin[c + 1])
  std::vector<int> order;
  std::vector<std::uint8_t> mask;     // 1 blob, 2 ring
  std::vector<std::uint8_t> scratch;
  std::vector<WeightedPixel> pixels;
};

template <typename Pixel>
void DetectBlobsIn(const core::Image& image, const BlobDetectorOptions& options, std::vector<core::Centroid>& blobs,
                   BlobDetectionStats& stats) {
  const int width = image.Width();
  const int height = image.Height();
  const Background background = EstimateBackground(image, options);
  Workspace work;
  FindRuns<Pixel>(image, background, work.runs, work.row_begin);
  LinkRuns(work.runs, work.row_begin, work.parent);

  // Components numbered in the raster order of their first run.
  const int run_count = static_cast<int>(work.runs.size());
  work.component_of_run.resize(work.runs.size());
  int components = 0;
  for (int i = 0; i < run_count; ++i) {
    const int root = FindRoot(work.parent, i);
    work.component_of_run[static_cast<std::size_t>(i)] =
        root == i ? components++ : work.component_of_run[static_cast<std::size_t>(root)];
  }
  stats.components = components;
  work.component_begin.assign(static_cast<std::size_t>(components) + 1, 0);
  for (int i = 0; i < run_count; ++i) ++work.component_begin[static_cast<std::size_t>(work.component_of_run[static_cast<std::size_t>(i)]) + 1];
  for (int c = 0; c < components; ++c) work.component_begin[static_cast<std::size_t>(c) + 1] += work.component_begin[static_cast<std::size_t>(c)];
  work.order.resize(work.runs.size());
  {
    std::vector<int> next(work.component_begin.begin(), work.component_begin.end() - 1);
    for (int i = 0; i < run_count; ++i) {
      work.order[static_cast<std::size_t>(next[static_cast<std::size_t>(work.component_of_run[static_cast<std::size_t>(i)])]++)] = i;
    }
  }

  const double min_area = std::numbers::pi * 0.25 * options.min_diameter_px * options.min_diameter_px;
  const double max_area = std::numbers::pi * 0.25 * options.max_diameter_px * options.max_diameter_px;
  const int ring = options.ring_px;
  for (int c = 0; c < components; ++c) {
    const int begin = work.component_begin[static_cast<std::size_t>(c)];
    const int end = work.component_begin[static_cast<std::size_t>(c) + 1];
    std::int64_t area = 0;
    int x_lo = width;
    int x_hi = 0;
    const int y_lo = work.runs[static_cast<std::size_t>(work.order[static_cast<std::size_t>(begin)])].y;
    int y_hi = y_lo;
    for (int k = begin; k < end; ++k) {
      const Run& run = work.runs[static_cast<std::size_t>(work.order[static_cast<std::size_t>(k)])];
      area += run.x1 - run.x0;
      x_lo = std::min(x_lo, run.x0);
      x_hi = std::max(x_hi, run.x1);
      y_hi = std::max(y_hi, run.y + 1);
    }
    if (static_cast<double>(area) < min_area) {
      ++stats.too_small;
      continue;
    }
    if (static_cast<double>(area) > max_area) {
      ++stats.too_large;
      continue;
    }
    // The blob's window: its bounding box and the ring, inside the image.
    const int wx0 = std::max(0, x_lo - ring);
    const int wy0 = std::max(0, y_lo - ring);
    const int wx1 = std::min(width, x_hi + ring);
    const int wy1 = std::min(height, y_hi + ring);
    const int ww = wx1 - wx0;
    const int wh = wy1 - wy0;
    work.mask.assign(static_cast<std::size_t>(ww * wh), 0);
    for (int k = begin; k < end; ++k) {
      const Run& run = work.runs[static_cast<std::size_t>(work.order[static_cast<std::size_t>(k)])];
      std::fill_n(work.mask.begin() + (run.y - wy0) * ww + (run.x0 - wx0), run.x1 - run.x0, std::uint8_t{1});
    }
    if (ring > 0) {
      // Dilation by a (2 ring + 1)² square: along rows, then along columns.
      work.scratch.assign(work.mask.size(), 0);
      for (int y = 0; y < wh; ++y) {
        for (int x = 0; x < ww; ++x) {
          if (work.mask[static_cast<std::size_t>(y * ww + x)] != 1) continue;
          const int a = std::max(0, x - ring);
          const int b = std::min(ww - 1, x + ring);
          std::fill(work.scratch.begin() + y * ww + a, work.scratch.begin() + y * ww + b + 1, std::uint8_t{1});
        }
      }
      for (int y = 0; y < wh; ++y) {
        for (int x = 0; x < ww; ++x) {
          if (work.scratch[static_cast<std::size_t>(y * ww + x)] == 0) continue;
          for (int v = std::max(0, y - ring); v <= std::min(wh - 1, y + ring); ++v) {
            std::uint8_t& m = work.mask[static_cast<std::size_t>(v * ww + x)];
            if (m == 0) m = 2;
          }
        }
      }
    }
    work.pixels.clear();
    for (int y = 0; y < wh; ++y) {
      const Pixel* row = RowPointer<Pixel>(image, wy0 + y);
      for (int x = 0; x < ww; ++x) {
        const std::uint8_t m = work.mask[static_cast<std::size_t>(y * ww + x)];
        if (m == 0) continue;
        const int grey = row[wx0 + x];
        // A ring pixel above the threshold belongs to another blob.
        if (m == 2 && grey >= background.ThresholdAt(wx0 + x, wy0 + y)) continue;
        const double weight = std::max(0.0, grey - background.LevelAt(wx0 + x, wy0 + y));
        work.pixels.push_back({x, y, weight, m == 1});
      }
    }
    const BlobMoments whole = Moments(work.pixels, [](const WeightedPixel&) { return true; });
    Eigen::Vector2d axis;
    const double roundness = Roundness(whole.covariance, &axis);
    std::optional<double> valley;
    if (roundness < kMergeTestRoundness && area >= kMergeTestMinArea) valley = FindValley(work.pixels, whole.mean, axis);
    if (!valley) {
      if (roundness < options.min_roundness) {
        ++stats.not_round;
        continue;
      }
      blobs.push_back(MakeCentroid(whole, wx0, wy0, false));
      continue;
    }
    if (!options.split_merged) {
      ++stats.merged;
      blobs.push_back(MakeCentroid(whole, wx0, wy0, true));
      continue;
    }
    ++stats.split;
    const Eigen::Vector2d mean = whole.mean;
    const double split = *valley;
    auto below = [&](const WeightedPixel& pixel) {
      return (Eigen::Vector2d(pixel.x, pixel.y) - mean).dot(axis) < split;
    };
    const BlobMoments low = Moments(work.pixels, below);
    const BlobMoments high = Moments(work.pixels, [&](const WeightedPixel& pixel) { return !below(pixel); });
    // The half holding the blob's first pixel first.
    const Run& first = work.runs[static_cast<std::size_t>(work.order[static_cast<std::size_t>(begin)])];
    const WeightedPixel first_pixel{first.x0 - wx0, first.y - wy0, 0.0, true};
    if (below(first_pixel)) {
      blobs.push_back(MakeCentroid(low, wx0, wy0, true));
      blobs.push_back(MakeCentroid(high, wx0, wy0, true));
    } else {
      blobs.push_back(MakeCentroid(high, wx0, wy0, true));
      blobs.push_back(MakeCentroid(low, wx0, wy0, true));
    }
  }
}

}  // namespace

void BlobDetectorOptions::Check() const {
  auto fail = [](const std::string& what) { throw core::Error("blob detector options: " + what); };
  if (!(threshold > 0.0 && threshold <= 1.0)) fail("threshold must be in (0, 1], got " + std::to_string(threshold));
  if (threshold_mode == ThresholdMode::kLocalBackground && (background_tile_px < 4 || background_tile_px > 4096)) {
    fail("background_tile_px must be in [4, 4096], got " + std::to_string(background_tile_px));
  }
  if (!(background_level <= 1.0)) fail("background_level must be at most 1 (negative: estimated), got " + std::to_string(background_level));
  if (ring_px < 0 || ring_px > 8) fail("ring_px must be in [0, 8], got " + std::to_string(ring_px));
  if (!(min_diameter_px >= 0.0 && std::isfinite(min_diameter_px))) {
    fail("min_diameter_px must be finite and non-negative, got " + std::to_string(min_diameter_px));
  }
  if (!(max_diameter_px >= min_diameter_px && std::isfinite(max_diameter_px))) {
    fail("max_diameter_px must be finite and at least min_diameter_px, got " + std::to_string(max_diameter_px));
  }
  if (!(min_roundness >= 0.0 && min_roundness <= 1.0)) fail("min_roundness must be in [0, 1], got " + std::to_string(min_roundness));
}

std::vector<core::Centroid> DetectBlobs(const core::Image& image, const BlobDetectorOptions& options,
                                        BlobDetectionStats* stats) {
  options.Check();
  BlobDetectionStats local_stats;
  std::vector<core::Centroid> blobs;
  if (!image.Empty()) {
    if (image.Format() == core::PixelFormat::kMono8) {
      DetectBlobsIn<std::uint8_t>(image, options, blobs, local_stats);
    } else {
      DetectBlobsIn<std::uint16_t>(image, options, blobs, local_stats);
    }
  }
  if (stats != nullptr) *stats = local_stats;
  return blobs;
}

}  // namespace opticap::detect
