#pragma once
// The priors of one frame's pose, besides the markers: each a small residual
// in marker-equivalent metres, automatically differentiated.
//
// Smoothness: a joint's change from the previous frame's pose,
//   rotation blocks   w_s · 2 vec(q_prev⁻¹ ⊗ q)  (≈ w_s · the rotation vector)
//   angle blocks      w_s · (θ − θ_prev)
//   root translation  w_t · (t − t_prev)
// scaled by PoseSolverInput::smoothness_weight (0 on a cold start).
// Rest: w_r · 2 vec(q) or w_r · θ, a faint pull toward the reference pose
// that settles what the markers leave free (a twist shared by two joints of
// the spine, the split of a head turn between the neck joints).
// Limits: w_l times how far a joint's angles lie beyond its enabled limits
// (core::JointLimits: Euler angles in the limits' order for a ball joint,
// the angles themselves for a hinge or universal joint), 0 within them.

#include <ceres/cost_function.h>

#include "opticap/solve/skeleton_model.h"
#include "pose_solver_input.h"

namespace opticap::solve {

struct PriorWeights {
  double smoothness_m_per_rad = 0.0;
  double smoothness_m_per_m = 0.0;
  double rest_m_per_rad = 0.0;
  double limit_m_per_rad = 0.0;
};

// Smoothness and rest on a joint's rotation or angles: the cost of the
// joint's rotation block (a root's: its quaternion, parameters + 3), or
// nullptr for a fixed joint. `input` must outlive the cost.
ceres::CostFunction* MakeRotationPrior(const ModelJoint& joint, const PoseSolverInput& input,
                                       const PriorWeights& weights);

// Smoothness of the root's translation (its first 3 parameters).
ceres::CostFunction* MakeTranslationPrior(const ModelJoint& root, const PoseSolverInput& input,
                                          const PriorWeights& weights);

// The limits of a ball, hinge or universal joint with enabled limits, on its
// rotation block; nullptr otherwise.
ceres::CostFunction* MakeLimitCost(const ModelJoint& joint, const PriorWeights& weights);

// Euler angles of a rotation R given as a unit quaternion w, x, y, z, in
// `order` (R = R_a0(angles[0]) · R_a1(angles[1]) · R_a2(angles[2]), a_i =
// core::EulerAxis(order, i)): the middle angle in [−π/2, π/2]. The same
// angles as core::EulerFromQuaternion away from gimbal lock, for any
// scalar type Ceres differentiates.
template <typename T>
void EulerAnglesOfQuaternion(core::EulerOrder order, const T* wxyz, T* angles);

}  // namespace opticap::solve

#include "joint_priors_inl.h"
