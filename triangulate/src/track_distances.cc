#include "track_distances.h"

#include <algorithm>
#include <cmath>

namespace opticap::triangulate {

int PointSeries::PresentCount() const { return static_cast<int>(std::count(ok.begin(), ok.end(), 1)); }

DistanceStats SeriesDistance(const PointSeries& a, const PointSeries& b) {
  DistanceAccumulator accumulator;
  const std::size_t size = std::min(a.size(), b.size());
  for (std::size_t i = 0; i < size; ++i) {
    if (a.ok[i] && b.ok[i]) accumulator.Add((a.p[i] - b.p[i]).norm());
  }
  return accumulator.Stats();
}

void DistanceAccumulator::Add(double distance) {
  if (count_ == 0) {
    min_ = max_ = distance;
  } else {
    min_ = std::min(min_, distance);
    max_ = std::max(max_, distance);
  }
  ++count_;
  sum_ += distance;
  sum_squares_ += distance * distance;
}

DistanceStats DistanceAccumulator::Stats() const {
  DistanceStats stats;
  stats.count = count_;
  if (count_ == 0) return stats;
  stats.mean = sum_ / count_;
  stats.sd = std::sqrt(std::max(0.0, sum_squares_ / count_ - stats.mean * stats.mean));
  stats.min = min_;
  stats.max = max_;
  return stats;
}

RobustStats RobustStatsOf(std::span<double> values) {
  RobustStats stats;
  stats.count = static_cast<int>(values.size());
  if (values.empty()) return stats;
  double sum = 0.0, sum2 = 0.0;
  for (const double value : values) {
    sum += value;
    sum2 += value * value;
  }
  const double mean = sum / static_cast<double>(values.size());
  stats.plain_sd = std::sqrt(std::max(0.0, sum2 / static_cast<double>(values.size()) - mean * mean));
  const auto middle = values.begin() + values.size() / 2;
  std::nth_element(values.begin(), middle, values.end());
  stats.median = *middle;
  for (double& value : values) value = std::abs(value - stats.median);
  std::nth_element(values.begin(), middle, values.end());
  stats.sd = 1.4826 * *middle;
  return stats;
}

}  // namespace opticap::triangulate
