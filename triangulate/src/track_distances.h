#pragma once
// Distances between markers over time, the labeller's evidence: a marker's
// positions sampled at a list of frames, and the statistics of the distance
// between two such series (plain and robust).

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace opticap::triangulate {

// Positions at the frames of a sampling; ok[i] false where there is none.
struct PointSeries {
  std::vector<Eigen::Vector3d> p;
  std::vector<char> ok;

  explicit PointSeries(std::size_t size = 0) : p(size, Eigen::Vector3d::Zero()), ok(size, 0) {}
  std::size_t size() const { return p.size(); }
  int PresentCount() const;
};

struct DistanceStats {
  int count = 0;
  double mean = 0.0;
  double sd = 0.0;
  double min = 0.0;
  double max = 0.0;
};

// Mean, standard deviation and range of |a − b| where both are present.
DistanceStats SeriesDistance(const PointSeries& a, const PointSeries& b);

class DistanceAccumulator {
 public:
  void Add(double distance);
  DistanceStats Stats() const;

 private:
  int count_ = 0;
  double sum_ = 0.0;
  double sum_squares_ = 0.0;
  double min_ = 0.0;
  double max_ = 0.0;
};

// Median and robust standard deviation (1.4826 × the median absolute
// deviation) of `values`, which are reordered, and their plain standard
// deviation; zeros for none.
struct RobustStats {
  int count = 0;
  double median = 0.0;
  double sd = 0.0;
  double plain_sd = 0.0;
};
RobustStats RobustStatsOf(std::span<double> values);

}  // namespace opticap::triangulate
