#pragma once
// Inverse kinematics of one frame: the pose of a SkeletonModel whose markers
// best match the observed ones, by Levenberg–Marquardt (Ceres) over the
// model's parameters (skeleton_model.h), with
//   - one residual per seen marker, weighted by its attachment weight, under
//     a robust loss (IkOptions::loss_scale_m), analytic Jacobians;
//   - rotations on a quaternion manifold, hinge and universal joints by
//     their angles;
//   - soft joint limits, smoothness toward the previous frame and a faint
//     pull toward the reference pose (joint_priors.h).
// A warm start begins at, and smooths toward, the parameters given (the
// previous frame's pose); a cold start begins at InitialParameters
// (initial_pose.h) without smoothness.
//
// A PoseSolver is one thread's workspace: it builds the problem once and
// reuses it for every frame. Not thread-safe; the model must outlive it.

#include <memory>
#include <vector>

#include "opticap/solve/frame_markers.h"
#include "opticap/solve/ik_options.h"
#include "opticap/solve/skeleton_model.h"

namespace opticap::solve {

struct PoseFit {
  int markers_used = 0;  // seen markers of positive weight
  double rms_m = 0.0;    // over those markers, of the distance model ↔ observed
  double max_m = 0.0;
  int iterations = 0;
  bool cold_start = false;
  bool converged = false;  // the solver stopped on a tolerance, not the iteration limit
};

class PoseSolver {
 public:
  // Throws core::Error when options fail Check.
  PoseSolver(const SkeletonModel& model, const IkOptions& options);
  ~PoseSolver();
  PoseSolver(const PoseSolver&) = delete;
  PoseSolver& operator=(const PoseSolver&) = delete;

  // Solves the frame into `parameters` (which, for a warm start, hold the
  // previous frame's pose: where it starts and what the smoothness pulls
  // toward, with the smoothness weights times `smoothness_scale`). Throws
  // core::Error when the sizes do not match the model or a warm start has
  // no parameters.
  PoseFit Solve(const FrameMarkers& markers, bool warm_start, std::vector<double>& parameters,
                double smoothness_scale = 1.0);

  // After Solve: per model marker, the distance from where the model puts
  // it to where it was seen (metres); NaN for a marker not seen.
  const std::vector<double>& MarkerErrors() const;

 private:
  struct Problem;
  std::unique_ptr<Problem> problem_;
};

}  // namespace opticap::solve
