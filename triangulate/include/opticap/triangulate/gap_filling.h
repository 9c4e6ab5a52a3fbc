#pragma once
// Gap filling of labelled trajectories: short runs of missing samples
// inside a marker's trajectory are filled from the marker's own motion
// (a cubic spline) or from markers that move rigidly with it (the same body
// segment). Filled samples are flagged core::SampleState::kFilled, with
// residual 0 and no cameras, so they are never mistaken for measured ones.

#include <cstdint>
#include <span>
#include <vector>

#include "opticap/core/trajectories.h"

namespace opticap::triangulate {

enum class GapFillMethod {
  kSpline,  // cubic Hermite through the samples on either side
  kRigid,   // from ≥ 3 markers of the same rigid group; gaps without them stay missing
  kAuto,    // rigid where the group allows it, spline otherwise
};

struct GapFillOptions {
  // Longest gap filled, in frames (10 frames = 83 ms at 120 Hz); 0 turns
  // gap filling off.
  int max_gap_frames = 10;
  GapFillMethod method = GapFillMethod::kAuto;
  // Measured samples on each side of a gap used by the spline to estimate
  // the velocity there (a quadratic fitted by least squares; a line from 2).
  int spline_context_samples = 4;

  // Throws core::Error when an option is out of range.
  void Check() const;
};

struct GapFillReport {
  std::int64_t gaps_found = 0;      // interior gaps (missing runs with samples on both sides)
  std::int64_t gaps_filled_spline = 0;
  std::int64_t gaps_filled_rigid = 0;
  std::int64_t gaps_unfilled = 0;   // longer than max_gap_frames, or no rigid fill under kRigid
  std::int64_t samples_filled = 0;
  int longest_gap_frames = 0;       // longest interior gap found, filled or not
  std::int64_t end_gaps = 0;        // missing runs at the start or end of a take: never filled
};

// Fills, per marker, each interior gap of at most max_gap_frames frames.
// rigid_groups lists marker indices that move rigidly together (the markers
// of one body segment; a marker may be in several groups). A gap is filled
// rigidly when, in every gap frame, at least 3 other markers of one of its
// groups are present both there and in the measured frame just before the
// gap or just after it: the marker's position in the frame of those markers
// (least-squares rigid fit) is carried from the frames around the gap into
// each gap frame, and the estimates from before and after are blended
// linearly across the gap. Otherwise (kSpline, kAuto) the gap is filled by
// a cubic Hermite curve between the samples on either side, with the
// velocities there estimated from spline_context_samples samples on each
// side. Only missing samples change: measured (and earlier filled) samples
// are kept as they are, and a gap at the start or end of the take is not
// extrapolated. Fills use the take as given, not one another, so the order
// of the markers does not matter. Throws core::Error for a marker index out
// of range or options out of range.
GapFillReport FillGaps(core::MarkerTrajectories& take, std::span<const std::vector<int>> rigid_groups,
                       const GapFillOptions& options);

}  // namespace opticap::triangulate
