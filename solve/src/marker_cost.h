#pragma once
// The residual of one marker in one frame, with analytic Jacobians:
//   r = w · (x_j + Q_j · m − p_observed)
// for a marker at offset m in joint j, Q_j and x_j given by forward
// kinematics along the joints from the root to j, w the marker's weight this
// frame (PoseSolverInput; 0 when the marker is not seen).
//
// Parameter blocks, root first: the root's translation (3) and rotation (4,
// w x y z), then the block of every other moving joint on the way to j
// (SkeletonModel's moving_chain). With v = p − x_k, the point's offset
// from joint k in the world:
//   root translation   dr/dt  = w · I
//   rotation block     dr/dδ  = −w · [v]× · Q_k  for R_k ← R_k · Exp(δ), the
//                      tangent of JointQuaternionManifold; given to Ceres as
//                      the ambient Jacobian dr/dδ · 2 Bᵀ, B = [q ⊗ (0, e_i)]
//   hinge              dr/dθ  = w · (Q_parent · a) × v
//   universal          dr/dθ1 = w · (Q_parent · a) × v,  dr/dθ2 = w · (Q_k · b) × v
//
// With MarkerGeometry::kFree (subject calibration) the geometry is
// optimised too: after the pose blocks come the offset of every joint on the
// path below the root (3 each, in its parent's frame) and then the marker's
// offset m (3), with
//   dr/d offset_k = w · Q_parent(k),   dr/dm = w · Q_j.

#include <vector>

#include <ceres/cost_function.h>

#include "opticap/solve/skeleton_model.h"
#include "pose_solver_input.h"

namespace opticap::solve {

enum class MarkerGeometry {
  kFixed,  // joint and marker offsets as the model has them
  kFree,   // joint and marker offsets are parameter blocks
};

// Where a subject calibration keeps the geometry it optimises: per joint its
// offset in its parent (the root's unused), per marker its offset in its joint.
struct SubjectGeometry {
  std::vector<Eigen::Vector3d> joint_offsets;
  std::vector<Eigen::Vector3d> marker_offsets;
};

class MarkerCost final : public ceres::CostFunction {
 public:
  // `model` and `input` must outlive the cost.
  MarkerCost(const SkeletonModel& model, int marker, const PoseSolverInput& input,
             MarkerGeometry geometry = MarkerGeometry::kFixed);

  // The parameter blocks to add the cost with, in its order: the pose's in
  // `parameters` (a vector of ParameterCount() values) and, for kFree, the
  // geometry's in `geometry`.
  std::vector<double*> ParameterBlocks(double* parameters, SubjectGeometry* geometry = nullptr) const;

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  const SkeletonModel& model_;
  int marker_;
  const PoseSolverInput& input_;
  MarkerGeometry geometry_;
  int pose_block_count_ = 0;
  std::vector<int> path_;            // joints from the root to the marker's joint, all of them
  std::vector<int> block_of_joint_;  // per path entry: its block index, -1 for a fixed joint; the root's rotation block
};

}  // namespace opticap::solve
