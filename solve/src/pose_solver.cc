#include "opticap/solve/pose_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include "joint_priors.h"
#include "marker_cost.h"
#include "pose_blocks.h"
#include "opticap/core/error.h"
#include "opticap/solve/initial_pose.h"
#include "opticap/solve/skeleton_data.h"
#include "pose_solver_input.h"
#include "quaternion_tangent.h"

namespace opticap::solve {

struct PoseSolver::Problem {
  Problem(const SkeletonModel& model, const IkOptions& options);

  const SkeletonModel& model;
  IkOptions options;
  PoseSolverInput input;
  std::vector<double> parameters;  // the blocks the problem optimises
  SkeletonData data;
  std::vector<double> marker_errors;
  JointQuaternionManifold quaternion_manifold;
  // The markers' loss: wide for the first stage of a cold start, whose
  // markers may lie far from the first guess, then IkOptions::loss_scale_m.
  ceres::CauchyLoss wide_loss;
  ceres::CauchyLoss narrow_loss;
  ceres::LossFunctionWrapper marker_loss;
  ceres::Problem problem;
  ceres::Solver::Options solver_options;
};

namespace {

// A cold start first solves with a loss this many times wider.
constexpr double kColdStartLossFactor = 10.0;

ceres::Problem::Options ProblemOptions() {
  ceres::Problem::Options options;
  // The manifold and the loss are members of PoseSolver::Problem, shared by
  // every block.
  options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return options;
}

}  // namespace

PoseSolver::Problem::Problem(const SkeletonModel& model_in, const IkOptions& options_in)
    : model(model_in),
      options(options_in),
      parameters(model_in.ReferenceParameters()),
      data(model_in),
      marker_errors(model_in.MarkerCount(), std::numeric_limits<double>::quiet_NaN()),
      wide_loss(kColdStartLossFactor * options_in.loss_scale_m),
      narrow_loss(options_in.loss_scale_m),
      marker_loss(&narrow_loss, ceres::DO_NOT_TAKE_OWNERSHIP),
      problem(ProblemOptions()) {
  input.marker_in_world.assign(model.MarkerCount(), Eigen::Vector3d::Zero());
  input.marker_weight.assign(model.MarkerCount(), 0.0);
  input.previous_parameters = parameters;

  const PriorWeights weights{options.smoothness_m_per_rad, options.smoothness_m_per_m, options.rest_m_per_rad,
                             options.limit_m_per_rad};
  AddPoseBlocks(model, parameters.data(), input, weights, /*root_priors=*/true, &quaternion_manifold, problem);
  for (int m = 0; m < model.MarkerCount(); ++m) {
    if (model.marker(m).weight <= 0.0) continue;
    auto* cost = new MarkerCost(model, m, input);
    problem.AddResidualBlock(cost, &marker_loss, cost->ParameterBlocks(parameters.data()));
  }

  // Each marker moves only the joints above it: the normal equations are
  // sparse enough that a sparse Cholesky beats a dense one (ik_bench: 0.65
  // ms a frame against 1.0 with dense normal Cholesky, 1.6 with dense QR).
  solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver_options.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
  solver_options.minimizer_type = ceres::TRUST_REGION;
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.gradient_tolerance = 1e-14;
  solver_options.parameter_tolerance = 1e-10;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
}

PoseSolver::PoseSolver(const SkeletonModel& model, const IkOptions& options) {
  options.Check();
  problem_ = std::make_unique<Problem>(model, options);
}

PoseSolver::~PoseSolver() = default;

PoseFit PoseSolver::Solve(const FrameMarkers& markers, bool warm_start, std::vector<double>& parameters,
                          double smoothness_scale) {
  Problem& p = *problem_;
  const SkeletonModel& model = p.model;
  if (static_cast<int>(markers.marker_in_world.size()) != model.MarkerCount() ||
      static_cast<int>(markers.seen.size()) != model.MarkerCount()) {
    throw core::Error("pose solver: " + std::to_string(markers.seen.size()) + " markers for a model of " +
                      std::to_string(model.MarkerCount()));
  }
  if (warm_start && static_cast<int>(parameters.size()) != model.ParameterCount()) {
    throw core::Error("pose solver: a warm start from " + std::to_string(parameters.size()) +
                      " parameters for a model of " + std::to_string(model.ParameterCount()));
  }
  PoseFit fit;
  fit.cold_start = !warm_start;
  for (int m = 0; m < model.MarkerCount(); ++m) {
    p.input.marker_in_world[m] = markers.marker_in_world[m];
    p.input.marker_weight[m] = markers.seen[m] ? model.marker(m).weight : 0.0;
    if (markers.seen[m] && model.marker(m).weight > 0.0) ++fit.markers_used;
  }
  if (warm_start) {
    std::copy(parameters.begin(), parameters.end(), p.parameters.begin());
    p.input.previous_parameters = parameters;
    p.input.smoothness_weight = smoothness_scale;
    p.solver_options.max_num_iterations = p.options.max_iterations;
  } else {
    // Copied into place: the problem's blocks point into p.parameters.
    const std::vector<double> initial = InitialParameters(model, markers);
    std::copy(initial.begin(), initial.end(), p.parameters.begin());
    p.input.previous_parameters = p.parameters;
    p.input.smoothness_weight = 0.0;
    p.solver_options.max_num_iterations = p.options.max_cold_iterations;
  }

  ceres::Solver::Summary summary;
  if (!warm_start) {
    // Far from the pose, a marker under the narrow loss hardly pulls at all.
    p.marker_loss.Reset(&p.wide_loss, ceres::DO_NOT_TAKE_OWNERSHIP);
    ceres::Solve(p.solver_options, &p.problem, &summary);
    fit.iterations += static_cast<int>(summary.iterations.size()) - 1;
    p.marker_loss.Reset(&p.narrow_loss, ceres::DO_NOT_TAKE_OWNERSHIP);
  }
  ceres::Solve(p.solver_options, &p.problem, &summary);
  fit.iterations += static_cast<int>(summary.iterations.size()) - 1;
  fit.converged = summary.termination_type == ceres::CONVERGENCE;
  parameters = p.parameters;

  ForwardKinematics(model, parameters, p.data);
  double sum_squares = 0.0;
  for (int m = 0; m < model.MarkerCount(); ++m) {
    p.marker_errors[m] = std::numeric_limits<double>::quiet_NaN();
    if (!markers.seen[m]) continue;
    const double error = (p.data.marker_in_world[m] - markers.marker_in_world[m]).norm();
    p.marker_errors[m] = error;
    if (model.marker(m).weight <= 0.0) continue;
    sum_squares += error * error;
    fit.max_m = std::max(fit.max_m, error);
  }
  fit.rms_m = fit.markers_used > 0 ? std::sqrt(sum_squares / fit.markers_used) : 0.0;
  return fit;
}

const std::vector<double>& PoseSolver::MarkerErrors() const { return problem_->marker_errors; }

}  // namespace opticap::solve
