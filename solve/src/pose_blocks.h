#pragma once
// One pose's part of a Ceres problem, as the pose solver and the subject
// calibration both build it: the pose's parameter blocks (the root's
// translation and rotation, every moving joint's block; rotations on
// `manifold`) and, on every moving joint but the root, its rotation prior
// and its limits (joint_priors.h). With `root_priors`, the root's
// translation and rotation priors too. The marker costs are the caller's.

#include <ceres/manifold.h>
#include <ceres/problem.h>

#include "joint_priors.h"
#include "opticap/solve/skeleton_model.h"
#include "pose_solver_input.h"

namespace opticap::solve {

// `parameters` (ParameterCount() values), `input` and `manifold` must
// outlive the problem.
void AddPoseBlocks(const SkeletonModel& model, double* parameters, const PoseSolverInput& input,
                   const PriorWeights& weights, bool root_priors, ceres::Manifold* manifold, ceres::Problem& problem);

}  // namespace opticap::solve
