#pragma once
// Low-pass filtering of marker trajectories before a skeleton is fitted to
// them, as motion-capture software does (a Butterworth or Woltring filter
// on the trajectories): measurement noise lies mostly above the frequencies
// of human motion, so removing it costs the motion little.
//
// The filter is a second-order Butterworth low-pass run forward and then
// backward over each run of consecutive present samples of each coordinate:
// fourth order and without phase lag (a filtered trajectory does not trail
// the measured one). The cut-off of each pass is raised by 1/0.802 so that
// the two passes together keep the −3 dB point at cutoff_hz (the correction
// for a twice-applied second-order filter). Each run is extended at both
// ends by its point reflection (2·x_end − x_inner) so that the filter starts
// and ends without a transient: a run holding a constant comes out
// unchanged, and one holding a straight line too but for what is left of
// the transient where the run is shorter than the extension (three cut-off
// periods at each end). Gaps split runs: nothing is filtered across
// them (fill them first, gap_filling.h, to filter through them).

#include <cstdint>

#include "opticap/core/trajectories.h"

namespace opticap::triangulate {

struct TrajectoryFilterOptions {
  // −3 dB frequency of the whole (two-pass) filter, Hz; 0 turns it off.
  double cutoff_hz = 0.0;
  // Runs shorter than this are left as measured: too short to tell motion
  // from noise.
  int min_run_samples = 4;

  // Throws core::Error when an option is out of range, or when cutoff_hz
  // (with the two-pass correction) is not below half of `rate_hz`.
  void Check(double rate_hz) const;
};

struct TrajectoryFilterReport {
  std::int64_t runs_filtered = 0;
  std::int64_t runs_too_short = 0;  // left as they were
  std::int64_t samples_filtered = 0;
};

// Filters every present sample of every marker in place (positions only;
// state and residual stay). Throws core::Error for options that fail Check
// at the take's rate.
TrajectoryFilterReport LowPassFilterTrajectories(core::MarkerTrajectories& take,
                                                 const TrajectoryFilterOptions& options);

}  // namespace opticap::triangulate
