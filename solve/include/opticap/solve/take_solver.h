#pragma once
// Inverse kinematics of a whole take: a PoseSolver per thread (pose_solver.h)
// over chunks of frames, each frame warm-started from the one before.
//
// Frames with too few seen markers (IkOptions::min_markers,
// min_marker_fraction) are not solved: their poses are interpolated between
// the nearest solved frames before and after (rotations by slerp, angles and
// the root's position linearly; held at the ends), and the report flags
// them. Chunks start cold `warmup_frames` before their first frame, so the
// motion is the same for any number of threads; the take's first chunk
// starts cold `warmup_frames` after its first frame and solves back to it,
// so that the first frame, too, is warm-started. A warm-up whose cold start
// fits poorly (IkOptions::poor_cold_start_rms_m) starts from a nearby frame
// whose cold start fits. Then each chunk's first frames are solved again
// warm from the previous chunk's last frame, and take that continuation
// for as long as it fits better (by 1 mm RMS): a warm-up caught in a wrong
// basin that its cold start did not show costs no frame either. This too
// reads only what the chunks solved, so it is the same for any number of
// threads.
//
// With IkOptions::smoothing_m_per_rad set, the solved motion is then swept
// forward and backward (smoothing_sweeps times), each solved frame solved
// again toward the midpoint of its neighbours: a smoother over the whole
// take rather than a pull toward the past, so it does not lag. Chunks read
// their neighbours' frames as the previous sweep left them, so this too is
// the same for any number of threads. Residuals are then the smoothed
// motion's.

#include <string>
#include <vector>

#include "opticap/core/motion.h"
#include "opticap/core/trajectories.h"
#include "opticap/solve/ik_options.h"
#include "opticap/solve/marker_binding.h"
#include "opticap/solve/skeleton_model.h"

namespace opticap::solve {

enum class FrameOutcome {
  kSolved,        // fitted to the frame's markers
  kInterpolated,  // too few markers: between its solved neighbours
};

struct FrameSolveReport {
  FrameOutcome outcome = FrameOutcome::kSolved;
  int markers_seen = 0;
  double rms_m = 0.0;  // solved frames: marker residual RMS and max
  double max_m = 0.0;
  int iterations = 0;  // Levenberg–Marquardt's, the smoothing sweeps' included
  bool cold_start = false;
  bool converged = false;  // the last solve stopped on a tolerance
};

struct MarkerSolveReport {
  std::string name;  // the model's
  int samples = 0;   // seen in solved frames
  double rms_m = 0.0;
  double max_m = 0.0;
};

struct TakeSolveReport {
  std::vector<FrameSolveReport> frames;    // per take frame
  std::vector<MarkerSolveReport> markers;  // per model marker
  std::vector<std::string> missing_markers;  // model markers the take lacks
  int frames_solved = 0;
  int frames_interpolated = 0;
  int cold_starts = 0;
  int frames_mended_at_seams = 0;  // chunk frames that took the previous chunk's continuation
  int smoothing_sweeps = 0;  // sweeps of the two-sided smoothing run (0: off)
  double rms_m = 0.0;  // over every seen sample of every solved frame
  double max_m = 0.0;
  double seconds = 0.0;  // wall time of the solve
  int threads = 1;
};

struct TakeSolution {
  std::vector<std::vector<double>> parameters;  // per frame (skeleton_model.h)
  core::Motion motion;                          // the same poses, at the take's rate
  TakeSolveReport report;
};

// Throws core::Error when options fail Check, no trajectory of the take
// matches the model's markers (BindMarkers), a sample is not finite
// (FrameMarkersOf), the take has no frame, or no frame has enough markers.
TakeSolution SolveTake(const SkeletonModel& model, const core::MarkerTrajectories& take, const IkOptions& options);

}  // namespace opticap::solve
