#include "track_reidentification.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace opticap::triangulate {
namespace {

constexpr int kMaxFitSamples = 24;
constexpr double kMaxResidual2 = 25.0;     // a single residual counts at most 5²
constexpr double kDistanceFloorM = 0.004;  // added to a pair's learned spread
// A pair's spread is its robust one, or this share of its plain one when
// larger (a distance that wanders now and then).
constexpr double kPlainSpreadShare = 0.5;
constexpr double kContinuityWeight = 4.0;  // a continuity residual counts as this many distances
constexpr double kContinuityFloorM = 0.004;
constexpr double kContinuityGrowthM = 0.002;  // per frame of gap
constexpr double kMaxAccelerationMPerS2 = 10.0;
constexpr int kMaxGrowthPasses = 6;
constexpr double kClearMargin = 4.0;  // a second best this much worse is clearly worse
// A label a track continues across a short gap (see Fit::close_continuity)
// is accepted up to this many times accept_cost: the marker has moved on
// from where the pair distances were learned, but it is the same marker.
constexpr double kContinuedAcceptFactor = 3.0;
constexpr std::int64_t kCloseGapFrames = 5;
constexpr int kMinDistances = 6;

double SquaredResidual(double x) { return x * x; }

// The measured position of `marker` nearest before `frame` (searching at most
// max_gap frames back), with a velocity (per frame) from the sample before it.
struct Endpoint {
  std::int64_t frame = -1;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
};

Endpoint LabelEndBefore(const LabellingWorkspace& workspace, int marker, std::int64_t frame, std::int64_t max_gap) {
  Endpoint end;
  for (std::int64_t f = frame - 1; f >= std::max<std::int64_t>(0, frame - 1 - max_gap); --f) {
    const Eigen::Vector3d* p = workspace.LabelledAt(marker, f);
    if (p == nullptr) continue;
    end.frame = f;
    end.p = *p;
    for (std::int64_t k = 1; k <= 3; ++k) {
      if (const Eigen::Vector3d* before = workspace.LabelledAt(marker, f - k)) {
        end.velocity = (*p - *before) / static_cast<double>(k);
        break;
      }
    }
    return end;
  }
  return end;
}

Endpoint LabelStartAfter(const LabellingWorkspace& workspace, int marker, std::int64_t frame, std::int64_t max_gap) {
  Endpoint start;
  for (std::int64_t f = frame + 1; f <= std::min(workspace.FrameCount() - 1, frame + 1 + max_gap); ++f) {
    const Eigen::Vector3d* p = workspace.LabelledAt(marker, f);
    if (p == nullptr) continue;
    start.frame = f;
    start.p = *p;
    for (std::int64_t k = 1; k <= 3; ++k) {
      if (const Eigen::Vector3d* after = workspace.LabelledAt(marker, f + k)) {
        start.velocity = (*after - *p) / static_cast<double>(k);
        break;
      }
    }
    return start;
  }
  return start;
}

// The track's own end samples: first (or last) measured frame and velocity.
Endpoint TrackEnd(const Track& track, std::int64_t first, std::int64_t end, bool at_start) {
  Endpoint result;
  const std::int64_t step = at_start ? 1 : -1;
  for (std::int64_t f = at_start ? first : end - 1; f >= first && f < end; f += step) {
    const TrackSample* sample = track.At(f);
    if (sample == nullptr) continue;
    result.frame = f;
    result.p = sample->p_in_world;
    for (std::int64_t k = 1; k <= 3; ++k) {
      if (const TrackSample* next = track.At(f + step * k)) {
        result.velocity = (next->p_in_world - sample->p_in_world) / static_cast<double>(step * k);
        break;
      }
    }
    return result;
  }
  return result;
}

double ContinuityResidual2(const Eigen::Vector3d& predicted, const Eigen::Vector3d& observed, std::int64_t gap,
                           double rate_hz) {
  const double seconds = static_cast<double>(gap) / rate_hz;
  const double tolerance = kContinuityFloorM + kContinuityGrowthM * static_cast<double>(gap) +
                           0.5 * kMaxAccelerationMPerS2 * seconds * seconds;
  return std::min(kMaxResidual2, SquaredResidual((predicted - observed).norm() / tolerance));
}

// What LabelFitCost needs of a track, whatever the label: the frames it is
// sampled at and its two ends.
struct TrackProbe {
  std::vector<std::int64_t> frames;
  Endpoint start, end;
};

TrackProbe ProbeTrack(const LabellingWorkspace& workspace, int t) {
  const Track& track = workspace.track(t);
  const std::int64_t first = workspace.First(t), end = workspace.End(t);
  std::vector<std::int64_t> present;
  for (std::int64_t f = first; f < end; ++f) {
    if (track.At(f) != nullptr) present.push_back(f);
  }
  TrackProbe probe;
  const std::size_t samples = std::min<std::size_t>(present.size(), kMaxFitSamples);
  for (std::size_t i = 0; i < samples; ++i) {
    probe.frames.push_back(present[samples == 1 ? 0 : i * (present.size() - 1) / (samples - 1)]);
  }
  probe.start = TrackEnd(track, first, end, true);
  probe.end = TrackEnd(track, first, end, false);
  return probe;
}

struct Fit {
  double cost = std::numeric_limits<double>::infinity();
  int distances = 0;            // distance residuals that went into it
  bool close_continuity = false;  // continues the label across a gap of at most kCloseGapFrames
  bool broken_continuity = false; // jumps away from the label across such a gap: it cannot be it
};

// Continuity's weight fades over long gaps, where a marker may have gone
// anywhere.
double ContinuityWeight(std::int64_t gap) {
  return kContinuityWeight * std::min(1.0, static_cast<double>(kCloseGapFrames) / static_cast<double>(std::max<std::int64_t>(1, gap)));
}

Fit FitCost(const LabellingWorkspace& workspace, const LabelPairModel& model, const LabellingOptions& options,
            int t, const TrackProbe& probe, int marker) {
  Fit fit;
  if (probe.frames.empty()) return fit;
  const Track& track = workspace.track(t);
  double sum = 0.0, weight = 0.0;
  for (const std::int64_t f : probe.frames) {
    const Eigen::Vector3d& p = track.At(f)->p_in_world;
    for (const int partner : model.Partners(marker)) {
      const Eigen::Vector3d* q = workspace.LabelledAt(partner, f);
      if (q == nullptr || workspace.HolderAt(partner, f) == t) continue;
      const RobustStats& stats = model.Pair(marker, partner);
      const double spread = std::max(stats.sd, kPlainSpreadShare * stats.plain_sd) + kDistanceFloorM;
      sum += std::min(kMaxResidual2, SquaredResidual(((p - *q).norm() - stats.median) / spread));
      weight += 1.0;
      ++fit.distances;
    }
  }

  const std::int64_t max_gap = std::llround(options.max_continuity_gap_s * workspace.RateHz());
  const Endpoint before = LabelEndBefore(workspace, marker, workspace.First(t), max_gap);
  if (before.frame >= 0) {
    const std::int64_t gap = probe.start.frame - before.frame;
    const double residual2 = ContinuityResidual2(before.p + before.velocity * static_cast<double>(gap),
                                                 probe.start.p, gap, workspace.RateHz());
    sum += ContinuityWeight(gap) * residual2;
    weight += ContinuityWeight(gap);
    fit.close_continuity = fit.close_continuity || (gap <= kCloseGapFrames && residual2 <= 1.0);
    fit.broken_continuity = fit.broken_continuity || (gap <= kCloseGapFrames && residual2 >= kMaxResidual2);
  }
  const Endpoint after = LabelStartAfter(workspace, marker, workspace.End(t) - 1, max_gap);
  if (after.frame >= 0) {
    const std::int64_t gap = after.frame - probe.end.frame;
    const double residual2 = ContinuityResidual2(probe.end.p + probe.end.velocity * static_cast<double>(gap),
                                                 after.p, gap, workspace.RateHz());
    sum += ContinuityWeight(gap) * residual2;
    weight += ContinuityWeight(gap);
    fit.close_continuity = fit.close_continuity || (gap <= kCloseGapFrames && residual2 <= 1.0);
    fit.broken_continuity = fit.broken_continuity || (gap <= kCloseGapFrames && residual2 >= kMaxResidual2);
  }
  if (weight == 0.0) return fit;
  fit.cost = sum / weight;
  return fit;
}

}  // namespace

double LabelFitCost(const LabellingWorkspace& workspace, const LabelPairModel& model,
                    const LabellingOptions& options, int t, int marker) {
  return FitCost(workspace, model, options, t, ProbeTrack(workspace, t), marker).cost;
}

int GrowLabels(const LabelPairModel& model, const LabellingOptions& options, LabellingWorkspace& workspace) {
  int total = 0;
  for (int pass = 0; pass < kMaxGrowthPasses; ++pass) {
    std::vector<int> order;
    for (int t = 0; t < workspace.TrackCount(); ++t) {
      if (workspace.label(t) < 0 && !workspace.duplicate(t) &&
          workspace.present_count(t) >= std::max(1, options.min_track_samples)) {
        order.push_back(t);
      }
    }
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return workspace.present_count(a) > workspace.present_count(b); });
    int assigned = 0;
    for (const int t : order) {
      const TrackProbe probe = ProbeTrack(workspace, t);
      double best = std::numeric_limits<double>::infinity(), second = best;
      int best_marker = -1;
      bool best_continues = false;
      for (int m = 0; m < workspace.MarkerCount(); ++m) {
        if (!workspace.LabelFree(m, workspace.First(t), workspace.End(t))) continue;
        const Fit fit = FitCost(workspace, model, options, t, probe, m);
        // Continuity alone vouches for a track only across a short gap.
        if (fit.broken_continuity || (fit.distances < kMinDistances && !fit.close_continuity)) continue;
        const double cost = fit.cost;
        if (cost < best) {
          second = best;
          best = cost;
          best_marker = m;
          best_continues = fit.close_continuity;
        } else if (cost < second) {
          second = cost;
        }
      }
      const double accept = (best_continues ? kContinuedAcceptFactor : 1.0) * options.accept_cost;
      if (best_marker < 0 || !(best <= accept)) continue;
      if (!(second >= options.ambiguity_ratio * best || second - best >= kClearMargin)) continue;
      workspace.Assign(t, best_marker);
      ++assigned;
    }
    total += assigned;
    if (assigned == 0) break;
  }
  return total;
}

}  // namespace opticap::triangulate
