#pragma once
// Options of the per-frame inverse kinematics (pose_solver.h, take_solver.h).
// Weights are in marker-equivalent metres: a prior residual of 0.001 costs
// what a marker 1 mm from where the model puts it costs.

namespace opticap::solve {

struct IkOptions {
  // Robust loss on each marker's residual (Cauchy, of this scale): a marker
  // further than a few scales from the model — swapped, a ghost, on a
  // different subject — pulls ever less on the pose.
  double loss_scale_m = 0.02;
  // Cost of a joint's rotation changing from the previous frame, per radian,
  // and of the root moving, per metre.
  double smoothness_m_per_rad = 0.004;
  double smoothness_m_per_m = 0.004;
  // Two-sided smoothing after the take is solved (take_solver.h; 0: off):
  // the cost of a joint's rotation differing from the midpoint of its
  // neighbouring frames' rotations, per radian. The solved motion is swept
  // smoothing_sweeps times, forward and backward, each frame solved again
  // toward the midpoint of its neighbours; the sweeps settle on the motion
  // that minimises the markers' and priors' cost plus
  // Σ_t ½ (smoothing_m_per_rad · |rotation change from frame t−1 to t|)².
  // Where the markers fix a joint well it barely moves; where they fix it
  // poorly (a clavicle, a toe, a hand with one marker) its frame-to-frame
  // noise is averaged away. It rounds off motion sharper than its reach, so
  // it is off by default.
  double smoothing_m_per_rad = 0.0;
  int smoothing_sweeps = 10;
  // Faint pull toward the reference pose, per radian: settles what the
  // markers leave free (skeleton_model.h, joint_priors.h).
  double rest_m_per_rad = 0.0005;
  // Cost of a joint angle beyond its limits, per radian.
  double limit_m_per_rad = 0.2;
  // Levenberg–Marquardt iterations from the previous frame's pose, and from
  // a cold start (initial_pose.h).
  int max_iterations = 30;
  int max_cold_iterations = 200;
  // Stop when an iteration lowers the cost by less than this fraction.
  double function_tolerance = 1e-6;
  // A frame is solved when at least this many of the model's markers are
  // seen and at least this fraction of them; other frames are interpolated
  // between their solved neighbours and flagged.
  int min_markers = 6;
  double min_marker_fraction = 0.3;
  // Take solving: frames are solved in chunks of this many, in parallel on
  // `threads` threads (0: one per core); each chunk starts from a cold
  // start `warmup_frames` before its first frame (the take's first chunk:
  // `warmup_frames` after it, solved backward to its first frame), so that
  // the result does not depend on the number of threads.
  int chunk_frames = 240;
  int warmup_frames = 10;
  int threads = 1;
  // A cold start whose marker residual RMS exceeds this left a limb's
  // markers beyond the loss's reach: it fell into a wrong basin (a forearm
  // turned round, a hand on the far side of the elbow). On the real takes a
  // cold start that fits lands at 4–19 mm RMS (the worst on 85_02's most
  // bent frames), one in a wrong basin at 35–60 mm. A chunk whose warm-up
  // would start from such a fit starts instead from the nearest frame, up
  // to cold_start_search_frames further from the chunk, whose cold start
  // fits (the best fitting one when none does).
  double poor_cold_start_rms_m = 0.02;
  int cold_start_search_frames = 60;
  // A frame whose last solved neighbour lies more than this many frames back
  // starts cold.
  int max_warm_gap_frames = 10;

  void Check() const;  // throws core::Error naming the option

  // Whether a frame with `seen` of a model's `marker_count` markers seen is
  // solved (min_markers, min_marker_fraction).
  bool EnoughMarkers(int seen, int marker_count) const {
    return seen >= min_markers && seen >= min_marker_fraction * marker_count;
  }
};

}  // namespace opticap::solve
