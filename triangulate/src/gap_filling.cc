#include "opticap/triangulate/gap_filling.h"

#include <algorithm>
#include <optional>
#include <string>

#include "opticap/core/error.h"

#include "polynomial_fit.h"
#include "opticap/triangulate/segment_placement.h"

namespace opticap::triangulate {
namespace {

// Markers need this many partners of their rigid group to be placed from it.
constexpr int kMinRigidPartners = 3;

struct Gap {
  int marker = 0;
  int before = 0;  // last present frame before the gap
  int after = 0;   // first present frame after it
  int Length() const { return after - before - 1; }
};

struct Fill {
  int frame = 0;
  int marker = 0;
  Eigen::Vector3d p_in_world;
};

// Where `gap.marker` is at `frame`, carried from `reference` (a frame where
// it is present) by the rigid motion of its group partners present in both.
std::optional<Eigen::Vector3d> RigidEstimate(const core::MarkerTrajectories& take, std::span<const int> group,
                                             int marker, int reference, int frame) {
  std::vector<Eigen::Vector3d> at_reference;
  std::vector<Eigen::Vector3d> at_frame;
  for (int partner : group) {
    if (partner == marker) continue;
    if (!take.At(reference, partner).Present() || !take.At(frame, partner).Present()) continue;
    at_reference.push_back(take.At(reference, partner).p_in_world);
    at_frame.push_back(take.At(frame, partner).p_in_world);
  }
  if (static_cast<int>(at_reference.size()) < kMinRigidPartners) return std::nullopt;
  const std::optional<SegmentPlacement> placement = FitSegmentPlacement(at_reference, at_frame, 1.0, false);
  if (!placement) return std::nullopt;
  return placement->Place(take.At(reference, marker).p_in_world);
}

// The gap's positions from one rigid group, or nullopt when some gap frame
// has no estimate from either side.
std::optional<std::vector<Eigen::Vector3d>> RigidFill(const core::MarkerTrajectories& take,
                                                      std::span<const int> group, const Gap& gap) {
  std::vector<Eigen::Vector3d> positions;
  for (int frame = gap.before + 1; frame < gap.after; ++frame) {
    const std::optional<Eigen::Vector3d> from_before = RigidEstimate(take, group, gap.marker, gap.before, frame);
    const std::optional<Eigen::Vector3d> from_after = RigidEstimate(take, group, gap.marker, gap.after, frame);
    if (from_before && from_after) {
      const double w = static_cast<double>(frame - gap.before) / static_cast<double>(gap.after - gap.before);
      positions.push_back((1.0 - w) * *from_before + w * *from_after);
    } else if (from_before || from_after) {
      positions.push_back(from_before ? *from_before : *from_after);
    } else {
      return std::nullopt;
    }
  }
  return positions;
}

// Appends to offsets/positions up to `context` consecutive present samples
// of `marker` from `end` on, going away from the gap in direction `step`
// (−1 before it, +1 after it); offsets are in frames from `origin`.
void GatherSide(const core::MarkerTrajectories& take, int marker, int end, int step, int context, int origin,
                std::vector<double>& offsets, std::vector<Eigen::Vector3d>& positions) {
  int gathered = 0;
  for (int frame = end; frame >= 0 && frame < take.FrameCount() && gathered < context; frame += step, ++gathered) {
    if (!take.At(frame, marker).Present()) break;
    offsets.push_back(static_cast<double>(frame - origin));
    positions.push_back(take.At(frame, marker).p_in_world);
  }
}

// Cubic Hermite curve between the samples at either end of the gap. The end
// velocities come from one cubic fitted by least squares to the samples on
// both sides (a quadratic from 3 of them, the chord's slope from 2): fitted
// across the gap, it is far less swayed by noise than slopes taken on each
// side alone, while the curve still meets the measured ends.
std::vector<Eigen::Vector3d> SplineFill(const core::MarkerTrajectories& take, const Gap& gap, int context) {
  const Eigen::Vector3d& p_before = take.At(gap.before, gap.marker).p_in_world;
  const Eigen::Vector3d& p_after = take.At(gap.after, gap.marker).p_in_world;
  const double span = static_cast<double>(gap.after - gap.before);
  std::vector<double> offsets;
  std::vector<Eigen::Vector3d> positions;
  GatherSide(take, gap.marker, gap.before, -1, context, gap.before, offsets, positions);
  GatherSide(take, gap.marker, gap.after, +1, context, gap.before, offsets, positions);
  Eigen::Vector3d v_before = (p_after - p_before) / span;
  Eigen::Vector3d v_after = v_before;
  if (offsets.size() >= 3) {
    const int degree = offsets.size() >= 4 ? 3 : 2;
    const PolynomialFit fit = FitPolynomial(offsets, positions, degree);
    v_before = fit.Derivative(0.0);
    v_after = fit.Derivative(span);
  }
  std::vector<Eigen::Vector3d> filled;
  for (int frame = gap.before + 1; frame < gap.after; ++frame) {
    const double s = static_cast<double>(frame - gap.before) / span;
    const double s2 = s * s;
    const double s3 = s2 * s;
    filled.push_back((2.0 * s3 - 3.0 * s2 + 1.0) * p_before + (s3 - 2.0 * s2 + s) * span * v_before +
                     (-2.0 * s3 + 3.0 * s2) * p_after + (s3 - s2) * span * v_after);
  }
  return filled;
}

}  // namespace

void GapFillOptions::Check() const {
  if (max_gap_frames < 0 || max_gap_frames > 1'000'000) {
    throw core::Error("gap fill options: max_gap_frames = " + std::to_string(max_gap_frames) +
                      " is not in [0, 1000000]");
  }
  if (method != GapFillMethod::kSpline && method != GapFillMethod::kRigid && method != GapFillMethod::kAuto) {
    throw core::Error("gap fill options: unknown method");
  }
  if (spline_context_samples < 1 || spline_context_samples > 100) {
    throw core::Error("gap fill options: spline_context_samples = " + std::to_string(spline_context_samples) +
                      " is not in [1, 100]");
  }
}

GapFillReport FillGaps(core::MarkerTrajectories& take, std::span<const std::vector<int>> rigid_groups,
                       const GapFillOptions& options) {
  options.Check();
  const int marker_count = take.MarkerCount();
  std::vector<std::vector<std::size_t>> groups_of_marker(static_cast<std::size_t>(marker_count));
  for (std::size_t g = 0; g < rigid_groups.size(); ++g) {
    for (int marker : rigid_groups[g]) {
      if (marker < 0 || marker >= marker_count) {
        throw core::Error("gap filling: rigid group " + std::to_string(g) + " names marker " +
                          std::to_string(marker) + " of " + std::to_string(marker_count));
      }
      std::vector<std::size_t>& groups = groups_of_marker[static_cast<std::size_t>(marker)];
      if (groups.empty() || groups.back() != g) groups.push_back(g);
    }
  }

  GapFillReport report;
  std::vector<Fill> fills;  // applied at the end: no fill is built on another
  for (int marker = 0; marker < marker_count; ++marker) {
    int frame = 0;
    while (frame < take.FrameCount()) {
      if (take.At(frame, marker).Present()) {
        ++frame;
        continue;
      }
      const int first = frame;
      while (frame < take.FrameCount() && !take.At(frame, marker).Present()) ++frame;
      if (first == 0 || frame == take.FrameCount()) {
        // Runs touching the start or end of the take (all of it, for a marker never seen).
        ++report.end_gaps;
        continue;
      }
      const Gap gap{marker, first - 1, frame};
      ++report.gaps_found;
      report.longest_gap_frames = std::max(report.longest_gap_frames, gap.Length());
      if (gap.Length() > options.max_gap_frames) {
        ++report.gaps_unfilled;
        continue;
      }
      std::optional<std::vector<Eigen::Vector3d>> positions;
      if (options.method != GapFillMethod::kSpline) {
        for (std::size_t g : groups_of_marker[static_cast<std::size_t>(marker)]) {
          positions = RigidFill(take, rigid_groups[g], gap);
          if (positions) break;
        }
        if (positions) ++report.gaps_filled_rigid;
      }
      if (!positions && options.method != GapFillMethod::kRigid) {
        positions = SplineFill(take, gap, options.spline_context_samples);
        ++report.gaps_filled_spline;
      }
      if (!positions) {
        ++report.gaps_unfilled;
        continue;
      }
      for (int i = 0; i < gap.Length(); ++i) {
        fills.push_back(Fill{gap.before + 1 + i, marker, (*positions)[static_cast<std::size_t>(i)]});
      }
    }
  }

  for (const Fill& fill : fills) {
    core::MarkerSample& sample = take.At(fill.frame, fill.marker);
    sample.p_in_world = fill.p_in_world;
    sample.residual_m = 0.0;
    sample.camera_mask = 0;
    sample.state = core::SampleState::kFilled;
  }
  report.samples_filled = static_cast<std::int64_t>(fills.size());
  return report;
}

}  // namespace opticap::triangulate
