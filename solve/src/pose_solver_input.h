#pragma once
// What the cost functions of one PoseSolver read for the frame being solved:
// the observed marker positions, each marker's weight this frame (0 for a
// marker not seen), and the targets and weights of the priors. The solver
// owns it and rewrites it before each solve; the cost functions hold
// pointers into it.

#include <vector>

#include <Eigen/Core>

namespace opticap::solve {

struct PoseSolverInput {
  std::vector<Eigen::Vector3d> marker_in_world;  // per model marker, metres
  std::vector<double> marker_weight;             // per model marker; 0: not seen this frame
  std::vector<double> previous_parameters;       // the smoothness prior's target (the previous frame)
  double smoothness_weight = 0.0;                // 0 on a cold start
};

}  // namespace opticap::solve
