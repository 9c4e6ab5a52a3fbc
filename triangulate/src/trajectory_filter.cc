#include "opticap/triangulate/trajectory_filter.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "opticap/core/error.h"

namespace opticap::triangulate {
namespace {

// A second-order pass run twice has its −3 dB point at 0.802 of the
// single pass's: (2^(1/2) − 1)^(1/4).
constexpr double kTwoPassCorrection = 0.802;

// Runs are extended at each end by this many cut-off periods' worth of
// samples, enough for the filter's start-up transient to die away.
constexpr double kPaddingPeriods = 3.0;

// y[n] = b0 x[n] + b1 x[n−1] + b2 x[n−2] − a1 y[n−1] − a2 y[n−2].
struct Biquad {
  double b0 = 0.0, b1 = 0.0, b2 = 0.0, a1 = 0.0, a2 = 0.0;
};

// Second-order Butterworth low-pass with its −3 dB point at cutoff_hz, by
// the bilinear transform with the cut-off pre-warped.
Biquad ButterworthLowPass(double cutoff_hz, double rate_hz) {
  const double k = std::tan(std::numbers::pi * cutoff_hz / rate_hz);
  const double norm = 1.0 / (1.0 + std::numbers::sqrt2 * k + k * k);
  Biquad filter;
  filter.b0 = k * k * norm;
  filter.b1 = 2.0 * filter.b0;
  filter.b2 = filter.b0;
  filter.a1 = 2.0 * (k * k - 1.0) * norm;
  filter.a2 = (1.0 - std::numbers::sqrt2 * k + k * k) * norm;
  return filter;
}

// One pass over `values`, starting from rest at values.front() (the state
// a constant input of that value would leave), so that a constant passes
// unchanged.
void RunForward(const Biquad& filter, std::vector<double>& values) {
  double x1 = values.front(), x2 = values.front();
  double y1 = values.front(), y2 = values.front();
  for (double& value : values) {
    const double x = value;
    const double y = filter.b0 * x + filter.b1 * x1 + filter.b2 * x2 - filter.a1 * y1 - filter.a2 * y2;
    x2 = x1;
    x1 = x;
    y2 = y1;
    y1 = y;
    value = y;
  }
}

// Filters run[0..n) forward and backward, extended at both ends by point
// reflection.
void FilterRun(const Biquad& filter, int padding, std::vector<double>& run, std::vector<double>& extended) {
  const int n = static_cast<int>(run.size());
  const int pad = std::min(padding, n - 1);
  extended.clear();
  for (int i = pad; i >= 1; --i) extended.push_back(2.0 * run.front() - run[i]);
  extended.insert(extended.end(), run.begin(), run.end());
  for (int i = 1; i <= pad; ++i) extended.push_back(2.0 * run.back() - run[n - 1 - i]);
  RunForward(filter, extended);
  std::reverse(extended.begin(), extended.end());
  RunForward(filter, extended);
  std::reverse(extended.begin(), extended.end());
  std::copy(extended.begin() + pad, extended.begin() + pad + n, run.begin());
}

}  // namespace

void TrajectoryFilterOptions::Check(double rate_hz) const {
  if (!(cutoff_hz >= 0.0) || !std::isfinite(cutoff_hz)) {
    throw core::Error("the filter's cut-off must be 0 (off) or a positive frequency, not " + std::to_string(cutoff_hz));
  }
  if (min_run_samples < 2) {
    throw core::Error("the filter's shortest run must be at least 2 samples, not " + std::to_string(min_run_samples));
  }
  if (cutoff_hz > 0.0 && !(cutoff_hz / kTwoPassCorrection < 0.5 * rate_hz)) {
    throw core::Error("the filter's cut-off of " + std::to_string(cutoff_hz) + " Hz is too high for a take at " +
                      std::to_string(rate_hz) + " Hz: it must stay below " +
                      std::to_string(0.5 * rate_hz * kTwoPassCorrection) + " Hz");
  }
}

TrajectoryFilterReport LowPassFilterTrajectories(core::MarkerTrajectories& take,
                                                 const TrajectoryFilterOptions& options) {
  options.Check(take.RateHz());
  TrajectoryFilterReport report;
  if (options.cutoff_hz == 0.0) return report;
  const Biquad filter = ButterworthLowPass(options.cutoff_hz / kTwoPassCorrection, take.RateHz());
  const int padding = static_cast<int>(std::ceil(kPaddingPeriods * take.RateHz() / options.cutoff_hz));
  std::vector<double> run;
  std::vector<double> extended;
  for (int marker = 0; marker < take.MarkerCount(); ++marker) {
    int first = 0;
    while (first < take.FrameCount()) {
      if (!take.At(first, marker).Present()) {
        ++first;
        continue;
      }
      int end = first;
      while (end < take.FrameCount() && take.At(end, marker).Present()) ++end;
      if (end - first < options.min_run_samples) {
        ++report.runs_too_short;
      } else {
        for (int axis = 0; axis < 3; ++axis) {
          run.clear();
          for (int frame = first; frame < end; ++frame) run.push_back(take.At(frame, marker).p_in_world[axis]);
          FilterRun(filter, padding, run, extended);
          for (int frame = first; frame < end; ++frame) take.At(frame, marker).p_in_world[axis] = run[frame - first];
        }
        ++report.runs_filtered;
        report.samples_filtered += end - first;
      }
      first = end;
    }
  }
  return report;
}

}  // namespace opticap::triangulate
