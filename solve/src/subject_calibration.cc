#include "opticap/solve/subject_calibration.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <thread>

#include <ceres/autodiff_cost_function.h>
#include <ceres/dynamic_autodiff_cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include "joint_priors.h"
#include "marker_cost.h"
#include "pose_blocks.h"
#include "opticap/core/error.h"
#include "opticap/solve/marker_binding.h"
#include "opticap/solve/pose_solver.h"
#include "opticap/solve/skeleton_data.h"
#include "opticap/solve/skeleton_model.h"
#include "opticap/solve/subject_scale.h"
#include "pose_solver_input.h"
#include "quaternion_tangent.h"
#include "ray_manifold.h"

namespace opticap::solve {
namespace {

constexpr int kMaxRangeFrames = 1500;
// How steep the wall at a bone's plausible range is: 1 mm beyond costs what
// a marker noise_m · (1 mm / kRangeWallSigmaM) off costs.
constexpr double kRangeWallSigmaM = 1e-4;
// A bone this close to an end of its range is reported as at it.
constexpr double kRangeEndM = 5e-4;

// weight · P · (x − x0): an offset kept near the template's, P = I, or
// P = a·aᵀ to hold only its component along a.
struct NearPrior {
  Eigen::Vector3d x0;
  double weight;
  Eigen::Matrix3d projection = Eigen::Matrix3d::Identity();

  template <typename T>
  bool operator()(const T* x, T* residuals) const {
    for (int i = 0; i < 3; ++i) {
      residuals[i] = T(0.0);
      for (int k = 0; k < 3; ++k) residuals[i] += weight * projection(i, k) * (x[k] - x0[k]);
    }
    return true;
  }
};

// The root's children's offsets held, as a whole, where the template has
// them: their mean (where the root's origin lies among them) and their net
// rotation about the root's origin, Σ o0_c × o_c / Σ |o0_c|² (how the root's
// frame is turned among them); each weight times its deviation.
struct RootChildrenPrior {
  std::vector<Eigen::Vector3d> offsets0;
  double weight;

  template <typename T>
  bool operator()(T const* const* offsets, T* residuals) const {
    const int count = static_cast<int>(offsets0.size());
    double length_squares = 0.0;
    for (const Eigen::Vector3d& o0 : offsets0) length_squares += o0.squaredNorm();
    for (int i = 0; i < 6; ++i) residuals[i] = T(0.0);
    for (int c = 0; c < count; ++c) {
      const Eigen::Vector3d& o0 = offsets0[c];
      const T* o = offsets[c];
      for (int i = 0; i < 3; ++i) residuals[i] += weight * (o[i] - o0[i]) / double(count);
      residuals[3] += weight * (o0[1] * o[2] - o0[2] * o[1]) * (o0.norm() / length_squares);
      residuals[4] += weight * (o0[2] * o[0] - o0[0] * o[2]) * (o0.norm() / length_squares);
      residuals[5] += weight * (o0[0] * o[1] - o0[1] * o[0]) * (o0.norm() / length_squares);
    }
    return true;
  }
};

// A bone's plausible lengths: within `fraction` of the scaled template's.
struct LengthRange {
  double low_m;
  double high_m;
};

LengthRange PlausibleLengths(double template_m, double fraction) {
  return {template_m * (1.0 - fraction), template_m * (1.0 + fraction)};
}

// weight · how far a bone's length |o| lies outside [low_m, high_m], 0
// within: a steep wall at the ends of its plausible range.
struct BoneLengthRange {
  double low_m;
  double high_m;
  double weight;

  template <typename T>
  bool operator()(const T* offset, T* residuals) const {
    using std::sqrt;
    const T length = sqrt(offset[0] * offset[0] + offset[1] * offset[1] + offset[2] * offset[2]);
    residuals[0] = T(0.0);
    if (length > T(high_m)) residuals[0] = weight * (length - high_m);
    if (length < T(low_m)) residuals[0] = weight * (low_m - length);
    return true;
  }
};

// weight · (left − mirrored right), mirrored = (−x, y, z).
struct MirrorPrior {
  double weight;

  template <typename T>
  bool operator()(const T* left, const T* right, T* residuals) const {
    residuals[0] = weight * (left[0] + right[0]);
    residuals[1] = weight * (left[1] - right[1]);
    residuals[2] = weight * (left[2] - right[2]);
    return true;
  }
};

// One frame of the calibration: what its costs read and the pose they move.
struct CalibrationFrame {
  PoseSolverInput input;
  std::vector<double> parameters;
  FrameMarkers markers;
};

// The frames to calibrate on, among `solved` (frame, pose) pairs in take
// order: the static ones (indices into `solved`), then for every degree of
// freedom of every joint the frames where it reaches its least and its
// greatest value (a joint's centre is best seen at the ends of its range),
// then frames spread evenly between, up to `count` in all (or the static
// ones alone, when there are more of them).
std::vector<int> PickFrames(const SkeletonModel& model, const std::vector<std::pair<int, std::vector<double>>>& solved,
                            const std::vector<int>& static_indices, int count) {
  const int n = static_cast<int>(solved.size());
  std::vector<int> picks = static_indices;  // indices into `solved`
  count = std::max(count, static_cast<int>(picks.size()));
  const auto pick = [&picks](int index) {
    if (std::find(picks.begin(), picks.end(), index) == picks.end()) picks.push_back(index);
  };
  for (const ModelJoint& joint : model.joints()) {
    if (joint.parameter_count == 0) continue;
    for (int component = 0; component < joint.tangent_count; ++component) {
      if (joint.joint.type == core::JointType::kFreeRoot && component < 3) continue;  // where it stands
      // The degree of freedom's value in each solved frame, computed once.
      std::vector<double> values(n);
      for (int index = 0; index < n; ++index) {
        const double* block = solved[index].second.data() + joint.first_parameter;
        if (joint.joint.type != core::JointType::kFreeRoot && joint.joint.type != core::JointType::kBall) {
          values[index] = block[component];
          continue;
        }
        const Eigen::AngleAxisd rotation(JointRotation(joint.joint, block));
        values[index] = (rotation.angle() * rotation.axis())[joint.joint.type == core::JointType::kFreeRoot
                                                                 ? component - 3
                                                                 : component];
      }
      pick(static_cast<int>(std::min_element(values.begin(), values.end()) - values.begin()));
      pick(static_cast<int>(std::max_element(values.begin(), values.end()) - values.begin()));
    }
  }
  if (static_cast<int>(picks.size()) > count) picks.resize(count);
  const int spread = count - static_cast<int>(picks.size());
  for (int i = 0; i < spread && n > 1; ++i) pick(static_cast<int>(std::lround(static_cast<double>(i) * (n - 1) / std::max(1, spread - 1))));
  std::sort(picks.begin(), picks.end());
  std::vector<int> frames;
  for (int index : picks) frames.push_back(solved[index].first);
  return frames;
}

// Sum of squared marker errors and their count and max, over the frames, for
// a model.
struct Misfit {
  double sum_squares = 0.0;
  int samples = 0;
  double max_m = 0.0;
  double Rms() const { return samples > 0 ? std::sqrt(sum_squares / samples) : 0.0; }
};

Misfit MisfitOf(const SkeletonModel& model, const std::vector<std::unique_ptr<CalibrationFrame>>& frames) {
  Misfit misfit;
  SkeletonData data(model);
  for (const auto& frame : frames) {
    ForwardKinematics(model, frame->parameters, data);
    for (int m = 0; m < model.MarkerCount(); ++m) {
      if (!frame->markers.seen[m] || model.marker(m).weight <= 0.0) continue;
      const double error = (data.marker_in_world[m] - frame->markers.marker_in_world[m]).norm();
      misfit.sum_squares += error * error;
      ++misfit.samples;
      misfit.max_m = std::max(misfit.max_m, error);
    }
  }
  return misfit;
}

// The twin of a "Left…" joint ("Right…"), -1 when there is none.
int RightTwin(const core::Skeleton& skeleton, int joint) {
  const std::string& name = skeleton.joint(joint).name;
  if (name.rfind("Left", 0) != 0) return -1;
  return skeleton.FindJoint("Right" + name.substr(4));
}

core::BodyTemplate WithGeometry(const core::BodyTemplate& scaled, const SubjectGeometry& geometry) {
  core::BodyTemplate subject = scaled;
  std::vector<core::Joint> joints = scaled.skeleton.joints();
  for (std::size_t j = 1; j < joints.size(); ++j) joints[j].offset_in_parent = geometry.joint_offsets[j];
  subject.skeleton = core::Skeleton(std::move(joints));
  for (std::size_t m = 0; m < subject.marker_set.markers.size(); ++m) {
    subject.marker_set.markers[m].offset_in_joint = geometry.marker_offsets[m];
  }
  subject.Check();
  return subject;
}

// What the markers cannot settle, held where the scaled template has it.
// A segment's frame can turn and, at the root, move with its markers and
// children's offsets turning and moving alike, and the poses making up for
// it; so:
// - the root's children's offsets keep their mean and net rotation
//   (RootChildrenPrior, sigma kGaugeSigmaM);
// - every other bone keeps its direction in its parent's frame (the
//   segment's long axis is the line to its child joint): its offset moves
//   on a RayManifold, its length alone free;
// - where along its axis a hinge's joint lies: the component of its offset
//   along the axis (sigma kGaugeSigmaM);
// - the offsets into and out of a segment that carries no marker (a lower
//   back, a neck) are held whole (constant): nothing on it says where its
//   joints are.
// A leaf segment turning about its hinge (a toe) is settled by its
// markers' priors alone. Holding directions and whole offsets exactly
// rather than by stiff priors leaves the problem far better conditioned.
constexpr double kGaugeSigmaM = 1e-4;

void AddGaugeHolds(const core::BodyTemplate& scaled, const SubjectGeometry& template_geometry,
                   const SubjectCalibrationOptions& options, RayManifold* ray_manifold, ceres::Problem& problem,
                   SubjectGeometry& geometry) {
  const core::Skeleton& skeleton = scaled.skeleton;
  const double weight = options.noise_m / kGaugeSigmaM;
  std::vector<bool> has_markers(skeleton.JointCount(), false);
  for (const core::MarkerAttachment& marker : scaled.marker_set.markers) has_markers[marker.joint] = true;

  std::vector<double*> root_children;
  std::vector<Eigen::Vector3d> root_children0;
  for (int j = 1; j < skeleton.JointCount(); ++j) {
    double* offset = geometry.joint_offsets[j].data();
    if (!problem.HasParameterBlock(offset)) continue;
    const core::Joint& joint = skeleton.joint(j);
    const Eigen::Vector3d& offset0 = template_geometry.joint_offsets[j];
    if (!has_markers[joint.parent] || !has_markers[j]) {
      problem.SetParameterBlockConstant(offset);
      continue;
    }
    if (joint.parent == 0) {
      root_children.push_back(offset);
      root_children0.push_back(offset0);
    } else if (offset0.norm() > 0.0) {
      problem.SetManifold(offset, ray_manifold);
    }
    if (joint.type != core::JointType::kHinge) continue;
    NearPrior prior{offset0, weight};
    prior.projection = joint.axis_a * joint.axis_a.transpose();
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<NearPrior, 3, 3>(new NearPrior(prior)), nullptr, offset);
  }
  if (root_children.empty()) return;
  auto* root = new ceres::DynamicAutoDiffCostFunction<RootChildrenPrior>(
      new RootChildrenPrior{root_children0, weight});
  for (std::size_t c = 0; c < root_children.size(); ++c) root->AddParameterBlock(3);
  root->SetNumResiduals(6);
  problem.AddResidualBlock(root, nullptr, root_children);
}

void CheckPositive(double value, const char* name) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw core::Error(std::string("subject calibration options: ") + name + " must be finite and positive");
  }
}

}  // namespace

void SubjectCalibrationOptions::Check() const {
  if (max_frames < 1) throw core::Error("subject calibration options: max_frames must be at least 1");
  CheckPositive(noise_m, "noise_m");
  CheckPositive(marker_offset_sigma_m, "marker_offset_sigma_m");
  CheckPositive(joint_offset_sigma_m, "joint_offset_sigma_m");
  CheckPositive(symmetry_sigma_m, "symmetry_sigma_m");
  if (!(bone_length_range > 0.0 && bone_length_range < 1.0)) {
    throw core::Error("subject calibration options: bone_length_range must be between 0 and 1");
  }
  if (max_iterations < 1) throw core::Error("subject calibration options: max_iterations must be at least 1");
  ik.Check();
}

SubjectCalibration CalibrateSubject(const core::BodyTemplate& body, const core::MarkerTrajectories& take,
                                    const std::vector<FrameRange>& ranges, const SubjectCalibrationOptions& options) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  const std::vector<int> range_frames = FramesOfRanges(ranges, take.FrameCount(), "subject calibration");
  const MarkerBinding binding = BindMarkers(SkeletonModel(body), take);
  SubjectCalibration calibration;
  SubjectCalibrationReport& report = calibration.report;
  report.scale = EstimateSubjectScale(body, take, binding, ranges);
  const core::BodyTemplate scaled = ScaledBodyTemplate(body, report.scale);
  const SkeletonModel model(scaled);

  // The frames, and a pose for each from inverse kinematics.
  // At most kMaxRangeFrames of the ranges are solved, evenly strided (a
  // long take's extremes are found as well at a few frames' spacing), and
  // every one-frame range's frame (a static trial).
  std::vector<int> static_frames;
  for (const FrameRange& range : ranges) {
    if (range.first == range.last) static_frames.push_back(range.first);
  }
  std::vector<int> candidates;
  std::vector<int> static_indices;  // into `candidates`, and so into `solved` below
  FrameMarkers markers(model.MarkerCount());
  const std::size_t stride = (range_frames.size() + kMaxRangeFrames - 1) / kMaxRangeFrames;
  for (std::size_t index = 0; index < range_frames.size(); ++index) {
    const int frame = range_frames[index];
    const bool is_static = std::find(static_frames.begin(), static_frames.end(), frame) != static_frames.end();
    if (index % stride != 0 && !is_static) continue;
    FrameMarkersOf(take, binding, frame, markers);
    if (options.ik.EnoughMarkers(markers.SeenCount(), model.MarkerCount())) {
      if (is_static) static_indices.push_back(static_cast<int>(candidates.size()));
      candidates.push_back(frame);
    } else if (is_static) {
      throw core::Error("subject calibration: static frame " + std::to_string(take.FirstFrame() + frame) + " has " +
                        std::to_string(markers.SeenCount()) + " of the template's " +
                        std::to_string(model.MarkerCount()) + " markers, too few to solve");
    }
  }
  if (candidates.empty()) {
    throw core::Error("subject calibration: none of the " + std::to_string(range_frames.size()) +
                      " frames asked for (from " + std::to_string(take.FirstFrame() + range_frames.front()) + " to " +
                      std::to_string(take.FirstFrame() + range_frames.back()) + ") has enough markers");
  }
  // The frames solved one after another with the scaled template (warm
  // from the one before where they are near enough).
  PoseSolver solver(model, options.ik);
  std::vector<std::pair<int, std::vector<double>>> solved;
  std::vector<double> parameters;
  for (int frame : candidates) {
    FrameMarkersOf(take, binding, frame, markers);
    const bool warm = !solved.empty() && frame - solved.back().first <= options.ik.max_warm_gap_frames;
    solver.Solve(markers, warm, parameters);
    solved.emplace_back(frame, parameters);
  }
  std::vector<std::unique_ptr<CalibrationFrame>> frames;
  std::size_t next = 0;
  report.frames = PickFrames(model, solved, static_indices, options.max_frames);
  for (int frame : report.frames) {
    auto calibration_frame = std::make_unique<CalibrationFrame>();
    FrameMarkersOf(take, binding, frame, calibration_frame->markers);
    while (solved[next].first != frame) ++next;
    calibration_frame->parameters = solved[next].second;
    frames.push_back(std::move(calibration_frame));
  }
  report.frames_used = static_cast<int>(frames.size());
  report.rms_before_m = MisfitOf(model, frames).Rms();

  // One problem over every pose and the geometry.
  SubjectGeometry geometry;
  for (const core::Joint& joint : scaled.skeleton.joints()) geometry.joint_offsets.push_back(joint.offset_in_parent);
  for (const core::MarkerAttachment& marker : scaled.marker_set.markers) {
    geometry.marker_offsets.push_back(marker.offset_in_joint);
  }
  const SubjectGeometry template_geometry = geometry;
  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  JointQuaternionManifold quaternion_manifold;
  ceres::CauchyLoss marker_loss(options.ik.loss_scale_m);
  ceres::Problem problem(problem_options);
  const PriorWeights pose_weights{0.0, 0.0, options.ik.rest_m_per_rad, options.ik.limit_m_per_rad};
  for (const auto& frame : frames) {
    PoseSolverInput& input = frame->input;
    input.marker_in_world = frame->markers.marker_in_world;
    input.marker_weight.assign(model.MarkerCount(), 0.0);
    input.previous_parameters = frame->parameters;
    input.smoothness_weight = 0.0;
    double* parameters = frame->parameters.data();
    AddPoseBlocks(model, parameters, input, pose_weights, /*root_priors=*/false, &quaternion_manifold, problem);
    for (int m = 0; m < model.MarkerCount(); ++m) {
      if (!frame->markers.seen[m] || model.marker(m).weight <= 0.0) continue;
      input.marker_weight[m] = model.marker(m).weight;
      auto* cost = new MarkerCost(model, m, input, MarkerGeometry::kFree);
      problem.AddResidualBlock(cost, &marker_loss, cost->ParameterBlocks(parameters, &geometry));
    }
  }
  const double marker_prior = options.noise_m / options.marker_offset_sigma_m;
  const double joint_prior = options.noise_m / options.joint_offset_sigma_m;
  const double symmetry_prior = options.noise_m / options.symmetry_sigma_m;
  for (int m = 0; m < model.MarkerCount(); ++m) {
    double* offset = geometry.marker_offsets[m].data();
    if (!problem.HasParameterBlock(offset)) continue;
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<NearPrior, 3, 3>(
                                 new NearPrior{template_geometry.marker_offsets[m], marker_prior}),
                             nullptr, offset);
  }
  for (int j = 1; j < model.JointCount(); ++j) {
    double* offset = geometry.joint_offsets[j].data();
    if (!problem.HasParameterBlock(offset)) continue;
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<NearPrior, 3, 3>(
                                 new NearPrior{template_geometry.joint_offsets[j], joint_prior}),
                             nullptr, offset);
    const double length0_m = template_geometry.joint_offsets[j].norm();
    if (length0_m > 0.0) {
      const LengthRange range = PlausibleLengths(length0_m, options.bone_length_range);
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<BoneLengthRange, 1, 3>(new BoneLengthRange{
                                   range.low_m, range.high_m, options.noise_m / kRangeWallSigmaM}),
                               nullptr, offset);
    }
    const int twin = RightTwin(scaled.skeleton, j);
    if (twin < 0) continue;
    double* twin_offset = geometry.joint_offsets[twin].data();
    if (!problem.HasParameterBlock(twin_offset)) continue;
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<MirrorPrior, 3, 3, 3>(new MirrorPrior{symmetry_prior}), nullptr, offset,
        twin_offset);
  }

  RayManifold ray_manifold;
  AddGaugeHolds(scaled, template_geometry, options, &ray_manifold, problem, geometry);

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = 1e-7;
  solver_options.num_threads = options.ik.threads > 0 ? options.ik.threads
                                                      : static_cast<int>(std::thread::hardware_concurrency());
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  report.iterations = static_cast<int>(summary.iterations.size()) - 1;
  report.converged = summary.termination_type == ceres::CONVERGENCE;

  calibration.subject = WithGeometry(scaled, geometry);
  const Misfit after = MisfitOf(SkeletonModel(calibration.subject), frames);
  report.rms_after_m = after.Rms();
  report.max_after_m = after.max_m;
  for (int j = 1; j < model.JointCount(); ++j) {
    const double template_m = template_geometry.joint_offsets[j].norm();
    const double subject_m = geometry.joint_offsets[j].norm();
    const LengthRange range = PlausibleLengths(template_m, options.bone_length_range);
    const bool at_range_end =
        template_m > 0.0 && (subject_m > range.high_m - kRangeEndM || subject_m < range.low_m + kRangeEndM);
    report.bones.push_back({scaled.skeleton.joint(j).name, template_m, subject_m, at_range_end});
  }
  for (int m = 0; m < model.MarkerCount(); ++m) {
    report.markers.push_back(
        {model.marker(m).name, (geometry.marker_offsets[m] - template_geometry.marker_offsets[m]).norm()});
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return calibration;
}

}  // namespace opticap::solve
