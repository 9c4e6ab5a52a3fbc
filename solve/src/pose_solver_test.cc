#include "opticap/solve/pose_solver.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "opticap/core/body_template.h"
#include "opticap/core/error.h"
#include "opticap/solve/marker_binding.h"
#include "opticap/solve/take_solver.h"
#include "opticap/triangulate/gap_filling.h"
#include "opticap/triangulate/trajectory_filter.h"
#include "solve_test_support.h"

namespace opticap::solve {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

void PrintErrors(const char* what, const core::Skeleton& skeleton, const MotionErrors& errors) {
  const auto name = [&skeleton](int joint) { return joint >= 0 ? skeleton.joint(joint).name.c_str() : "-"; };
  std::printf(
      "%s: joint position max %.4f mm (%s), RMS %.4f mm; local angle max %.4f deg (%s), RMS %.4f deg; world angle max "
      "%.4f deg (%s), RMS %.4f deg\n",
      what, errors.max_position_m * 1e3, name(errors.worst_position_joint), errors.rms_position_m * 1e3,
      errors.max_local_angle_rad / kDeg, name(errors.worst_local_angle_joint), errors.rms_local_angle_rad / kDeg,
      errors.max_world_angle_rad / kDeg, name(errors.worst_world_angle_joint), errors.rms_world_angle_rad / kDeg);
}

TEST(PoseSolverTest, ColdStartOnPerfectMarkersFindsTheTruePose) {
  const core::BodyTemplate subject = core::BuiltInBodyTemplate("cmu41");
  const SkeletonModel model(subject);
  for (const synthetic::MotionKind kind :
       {synthetic::MotionKind::kWalk, synthetic::MotionKind::kRangeOfMotion, synthetic::MotionKind::kJump}) {
    const SyntheticTake take = MakeSyntheticTake(subject, {kind, 600});
    const MarkerBinding binding = BindMarkers(model, take.markers);
    PoseSolver solver(model, {});
    core::Motion solved;
    std::vector<int> frames;
    for (int frame = 0; frame < take.truth.FrameCount(); frame += 50) {
      FrameMarkers markers;
      FrameMarkersOf(take.markers, binding, frame, markers);
      std::vector<double> parameters;
      const PoseFit fit = solver.Solve(markers, /*warm_start=*/false, parameters);
      EXPECT_LT(fit.rms_m, 1e-4) << synthetic::ToString(kind) << " frame " << frame;
      solved.frames.push_back(model.PoseFromParameters(parameters));
      frames.push_back(frame);
    }
    core::Motion truth;
    for (int frame : frames) truth.frames.push_back(take.truth.frames[frame]);
    const MotionErrors errors =
        CompareMotions(subject.skeleton, truth, solved, DeterminedJointsOfCmuSkeleton(subject.skeleton));
    PrintErrors(std::string(synthetic::ToString(kind)).c_str(), subject.skeleton, errors);
    EXPECT_LT(errors.max_position_m, 1e-3);
    EXPECT_LT(errors.max_local_angle_rad, 0.5 * kDeg);
    EXPECT_LT(errors.max_world_angle_rad, 0.5 * kDeg);
  }
}

// Frames 0..frame_count of the walk: truth and the solver's whole-take answer.
struct SolvedWalk {
  SyntheticTake take;
  TakeSolution solution;
};

SolvedWalk SolveWalk(const SyntheticTakeOptions& take_options, const IkOptions& ik_options = {}) {
  SolvedWalk walk;
  walk.take = MakeSyntheticTake(core::BuiltInBodyTemplate("cmu41"), take_options);
  walk.solution = SolveTake(SkeletonModel(walk.take.subject), walk.take.markers, ik_options);
  return walk;
}

TEST(TakeSolverTest, PerfectMarkersGiveTheTrueMotion) {
  const SolvedWalk walk = SolveWalk({synthetic::MotionKind::kWalk, 240});
  const core::Skeleton& skeleton = walk.take.subject.skeleton;
  const MotionErrors errors =
      CompareMotions(skeleton, walk.take.truth, walk.solution.motion, DeterminedJointsOfCmuSkeleton(skeleton));
  PrintErrors("walk, perfect markers", skeleton, errors);
  EXPECT_LT(errors.max_position_m, 1e-3);
  EXPECT_LT(errors.max_local_angle_rad, 0.5 * kDeg);
  EXPECT_LT(errors.max_world_angle_rad, 0.5 * kDeg);
  const TakeSolveReport& report = walk.solution.report;
  EXPECT_EQ(report.frames_solved, 240);
  EXPECT_EQ(report.frames_interpolated, 0);
  EXPECT_LT(report.rms_m, 1e-4);
  EXPECT_TRUE(report.missing_markers.empty());
  ASSERT_EQ(report.markers.size(), 41u);
  EXPECT_EQ(report.markers.front().samples, 240);
}

// The take as motion-capture software prepares it for the solve: gaps
// filled from the markers of the same segment, trajectories low-pass
// filtered (zero-phase) at `cutoff_hz`.
void FillAndFilter(const SkeletonModel& model, double cutoff_hz, core::MarkerTrajectories& take) {
  triangulate::GapFillOptions gap_filling;
  gap_filling.max_gap_frames = 10;
  triangulate::FillGaps(take, TrajectoriesBySegment(model, BindMarkers(model, take)), gap_filling);
  triangulate::TrajectoryFilterOptions filter;
  filter.cutoff_hz = cutoff_hz;
  triangulate::LowPassFilterTrajectories(take, filter);
}

constexpr double kFilterHz = 12.0;

TEST(TakeSolverTest, NoisyAndMissingMarkersStayWithinTheGoal) {
  SolvedWalk walk = SolveWalk({synthetic::MotionKind::kWalk, 240, 0.001, 0.05, 3});
  const core::Skeleton& skeleton = walk.take.subject.skeleton;
  const ComparedJoints compared = DeterminedJointsOfCmuSkeleton(skeleton);
  const MotionErrors errors = CompareMotions(skeleton, walk.take.truth, walk.solution.motion, compared);
  PrintErrors("walk, 1 mm noise, 5 % missing", skeleton, errors);
  // The goal holds as an RMS over joints and frames. Single frames of the
  // joints one marker turns (toes, hands, clavicles) go further: 1 mm of
  // noise on a marker 4 cm from its joint is 1.4 degrees.
  EXPECT_LT(errors.rms_position_m, 5e-3);
  EXPECT_LT(errors.rms_local_angle_rad, 3.0 * kDeg);
  EXPECT_LT(errors.rms_world_angle_rad, 3.0 * kDeg);
  std::printf("marker residual RMS %.3f mm, max %.3f mm\n", walk.solution.report.rms_m * 1e3,
              walk.solution.report.max_m * 1e3);

  // Filled and filtered first, the errors about halve, but for a frame's
  // marker that is missing at the take's first frame, which no gap filling
  // reaches (an end gap): that frame's clavicle and upper arm stay as far
  // off as without filtering.
  const SkeletonModel model(walk.take.subject);
  FillAndFilter(model, kFilterHz, walk.take.markers);
  const TakeSolution filtered = SolveTake(model, walk.take.markers, {});
  const MotionErrors filtered_errors = CompareMotions(skeleton, walk.take.truth, filtered.motion, compared);
  PrintErrors("the same, gaps filled and filtered at 12 Hz", skeleton, filtered_errors);
  EXPECT_EQ(filtered.report.frames_interpolated, 0);
  EXPECT_LT(filtered_errors.rms_position_m, 0.6 * errors.rms_position_m);
  EXPECT_LT(filtered_errors.rms_local_angle_rad, 0.6 * errors.rms_local_angle_rad);
  EXPECT_LT(filtered_errors.rms_world_angle_rad, 0.6 * errors.rms_world_angle_rad);
  EXPECT_LT(filtered_errors.max_position_m, 0.75 * errors.max_position_m);
}

TEST(TakeSolverTest, FilteringPerfectMarkersCostsTheMotionLittle) {
  SyntheticTake take = MakeSyntheticTake(core::BuiltInBodyTemplate("cmu41"), {synthetic::MotionKind::kWalk, 240});
  const SkeletonModel model(take.subject);
  FillAndFilter(model, kFilterHz, take.markers);
  const TakeSolution solution = SolveTake(model, take.markers, {});
  const core::Skeleton& skeleton = take.subject.skeleton;
  const MotionErrors errors =
      CompareMotions(skeleton, take.truth, solution.motion, DeterminedJointsOfCmuSkeleton(skeleton));
  PrintErrors("walk, perfect markers filtered at 12 Hz", skeleton, errors);
  // What the filter takes from the motion itself: the quick swing of the
  // foot at heel strike and toe off.
  EXPECT_LT(errors.max_position_m, 3e-3);
  EXPECT_LT(errors.max_local_angle_rad, 1.5 * kDeg);
  EXPECT_LT(errors.rms_position_m, 0.5e-3);
}

// `opticap solve --smooth 0.6`: a joint turning 1 degree between frames
// costs what a marker 0.6 mm off costs.
constexpr double kSmoothingMPerRad = 0.6e-3 / kDeg;

IkOptions Smoothing() {
  IkOptions options;
  options.smoothing_m_per_rad = kSmoothingMPerRad;
  return options;
}

TEST(TakeSolverTest, SmoothingAveragesAwayTheNoiseOfPoorlyFixedJoints) {
  SolvedWalk walk = SolveWalk({synthetic::MotionKind::kWalk, 240, 0.001, 0.05, 3});
  const core::Skeleton& skeleton = walk.take.subject.skeleton;
  const ComparedJoints compared = DeterminedJointsOfCmuSkeleton(skeleton);
  const SkeletonModel model(walk.take.subject);
  const MotionErrors raw = CompareMotions(skeleton, walk.take.truth, walk.solution.motion, compared);

  const TakeSolution smoothed = SolveTake(model, walk.take.markers, Smoothing());
  const MotionErrors errors = CompareMotions(skeleton, walk.take.truth, smoothed.motion, compared);
  PrintErrors("walk, 1 mm noise, 5 % missing, smoothed", skeleton, errors);
  EXPECT_EQ(smoothed.report.smoothing_sweeps, IkOptions{}.smoothing_sweeps);
  // The clavicles, toes and hands, which one marker each turns, lose most
  // of their frame-to-frame noise; the markers' residual hardly grows.
  EXPECT_LT(errors.rms_position_m, 0.75 * raw.rms_position_m);
  EXPECT_LT(errors.rms_local_angle_rad, 0.6 * raw.rms_local_angle_rad);
  EXPECT_LT(errors.max_position_m, 0.7 * raw.max_position_m);
  EXPECT_LT(errors.max_local_angle_rad, 0.5 * raw.max_local_angle_rad);
  EXPECT_LT(smoothed.report.rms_m, 1.1 * walk.solution.report.rms_m);

  // Filled, filtered and smoothed: on this take the position maximum falls
  // within the goal and the angle maximum (the left upper arm at the take's
  // first frame, where LFRM is missing, the filter leaves the end sample's
  // noise and smoothing has one neighbour) just above it. Over noise seeds
  // 1 to 6 the maxima span 4.3–6.2 mm and 3.2–4.8 degrees, most of them at
  // the first frame.
  FillAndFilter(model, kFilterHz, walk.take.markers);
  const TakeSolution all = SolveTake(model, walk.take.markers, Smoothing());
  const MotionErrors all_errors = CompareMotions(skeleton, walk.take.truth, all.motion, compared);
  PrintErrors("the same, gaps filled, filtered at 12 Hz and smoothed", skeleton, all_errors);
  EXPECT_LT(all_errors.max_position_m, 5e-3);
  EXPECT_LT(all_errors.max_local_angle_rad, 3.5 * kDeg);
  EXPECT_LT(all_errors.rms_local_angle_rad, 1.0 * kDeg);
  // Away from the take's ends the maxima are those of the joints one marker
  // turns under 1 mm of noise: about 3 degrees on any seed.
  std::vector<int> inner_frames;
  for (int frame = 5; frame + 5 < walk.take.markers.FrameCount(); ++frame) inner_frames.push_back(frame);
  const MotionErrors inner_errors = CompareMotions(skeleton, walk.take.truth, all.motion, compared, inner_frames);
  PrintErrors("the same, 5 frames at either end left out", skeleton, inner_errors);
  EXPECT_LT(inner_errors.max_local_angle_rad, 3.5 * kDeg);
}

TEST(TakeSolverTest, SmoothingPerfectMarkersCostsTheMotionLittle) {
  const SolvedWalk walk = SolveWalk({synthetic::MotionKind::kWalk, 240});
  const core::Skeleton& skeleton = walk.take.subject.skeleton;
  const TakeSolution smoothed = SolveTake(SkeletonModel(walk.take.subject), walk.take.markers, Smoothing());
  const MotionErrors errors =
      CompareMotions(skeleton, walk.take.truth, smoothed.motion, DeterminedJointsOfCmuSkeleton(skeleton));
  PrintErrors("walk, perfect markers, smoothed", skeleton, errors);
  // What smoothing takes from the motion itself: the toes' snap at toe off.
  EXPECT_LT(errors.max_local_angle_rad, 3.0 * kDeg);
  EXPECT_LT(errors.max_position_m, 3e-3);
  EXPECT_LT(errors.rms_position_m, 0.2e-3);
  EXPECT_LT(errors.rms_local_angle_rad, 0.2 * kDeg);
}

TEST(TakeSolverTest, ASwappedPairOfMarkersHardlyMovesTheJoints) {
  const SyntheticTakeOptions options{synthetic::MotionKind::kWalk, 120};
  const SolvedWalk clean = SolveWalk(options);
  SyntheticTake swapped = clean.take;
  // LKNE and RKNE trade places for 20 frames, as a labelling swap would have them.
  const int left = swapped.markers.FindMarker("LKNE");
  const int right = swapped.markers.FindMarker("RKNE");
  for (int frame = 50; frame < 70; ++frame) std::swap(swapped.markers.At(frame, left), swapped.markers.At(frame, right));
  const TakeSolution solution = SolveTake(SkeletonModel(swapped.subject), swapped.markers, {});
  ComparedJoints all;
  for (int joint = 0; joint < swapped.subject.skeleton.JointCount(); ++joint) all.local_angles.push_back(joint);
  const MotionErrors change = CompareMotions(swapped.subject.skeleton, clean.solution.motion, solution.motion, all);
  PrintErrors("knee markers swapped for 20 frames, against the clean solve", swapped.subject.skeleton, change);
  EXPECT_LT(change.max_local_angle_rad, 5.0 * kDeg);
}

TEST(TakeSolverTest, TheMotionDoesNotDependOnTheThreadCount) {
  const SyntheticTake take = MakeSyntheticTake(core::BuiltInBodyTemplate("cmu41"), {synthetic::MotionKind::kJump, 100});
  const SkeletonModel model(take.subject);
  IkOptions options;
  options.chunk_frames = 30;
  const TakeSolution one = SolveTake(model, take.markers, options);
  options.threads = 3;
  const TakeSolution three = SolveTake(model, take.markers, options);
  EXPECT_EQ(three.report.threads, 3);
  EXPECT_EQ(one.parameters, three.parameters);
  options.smoothing_m_per_rad = kSmoothingMPerRad;
  const TakeSolution smoothed_three = SolveTake(model, take.markers, options);
  options.threads = 1;
  const TakeSolution smoothed_one = SolveTake(model, take.markers, options);
  EXPECT_EQ(smoothed_one.parameters, smoothed_three.parameters);
  EXPECT_NE(smoothed_one.parameters, one.parameters);
  // Every chunk starts cold in its warm-up frames (the first one after its
  // own first frame), which the report does not count.
  EXPECT_EQ(one.report.cold_starts, 0);
}

TEST(TakeSolverTest, FramesWithTooFewMarkersAreInterpolatedAndFlagged) {
  SyntheticTake take = MakeSyntheticTake(core::BuiltInBodyTemplate("cmu41"), {synthetic::MotionKind::kWalk, 60});
  for (int frame = 20; frame < 25; ++frame) {
    for (int marker = 5; marker < take.markers.MarkerCount(); ++marker) {
      take.markers.At(frame, marker).state = core::SampleState::kMissing;
    }
  }
  const TakeSolution solution = SolveTake(SkeletonModel(take.subject), take.markers, {});
  EXPECT_EQ(solution.report.frames_interpolated, 5);
  for (int frame = 0; frame < 60; ++frame) {
    const bool gap = frame >= 20 && frame < 25;
    EXPECT_EQ(solution.report.frames[frame].outcome, gap ? FrameOutcome::kInterpolated : FrameOutcome::kSolved);
  }
  // Between its neighbours, a 5-frame gap of a walk is within 15 mm of the
  // truth (the swinging foot moves fastest).
  const core::Skeleton& skeleton = take.subject.skeleton;
  const MotionErrors errors = CompareMotions(skeleton, take.truth, solution.motion,
                                             DeterminedJointsOfCmuSkeleton(skeleton), {20, 21, 22, 23, 24});
  PrintErrors("interpolated frames", skeleton, errors);
  EXPECT_LT(errors.max_position_m, 0.015);
}

TEST(TakeSolverTest, BadInputIsAClearError) {
  const core::BodyTemplate subject = core::BuiltInBodyTemplate("cmu41");
  const SkeletonModel model(subject);
  const SyntheticTake take = MakeSyntheticTake(subject, {synthetic::MotionKind::kWalk, 5});
  // Unlabelled trajectories, as reconstruct writes them without --markerset.
  std::vector<std::string> names;
  for (int i = 0; i < 41; ++i) names.push_back("*" + std::to_string(i));
  const core::MarkerTrajectories unlabelled(names, 5, 120.0);
  try {
    SolveTake(model, unlabelled, {});
    FAIL() << "an unlabelled take was solved";
  } catch (const core::Error& error) {
    EXPECT_NE(std::string(error.what()).find("*0"), std::string::npos) << error.what();
  }
  core::MarkerTrajectories with_nan = take.markers;
  with_nan.At(3, with_nan.FindMarker("LELB")).p_in_world.x() = std::numeric_limits<double>::quiet_NaN();
  try {
    SolveTake(model, with_nan, {});
    FAIL() << "a NaN marker was solved";
  } catch (const core::Error& error) {
    EXPECT_NE(std::string(error.what()).find("LELB at frame 4"), std::string::npos) << error.what();
  }
  core::MarkerTrajectories none_seen = take.markers;
  for (int frame = 0; frame < 5; ++frame) {
    for (int marker = 0; marker < 41; ++marker) none_seen.At(frame, marker).state = core::SampleState::kMissing;
  }
  EXPECT_THROW(SolveTake(model, none_seen, {}), core::Error);
  // A take without some of the template's markers: solved, the absent ones named.
  std::vector<std::string> fewer(take.markers.Names().begin(), take.markers.Names().end() - 2);
  core::MarkerTrajectories partial(fewer, 5, 120.0);
  for (int frame = 0; frame < 5; ++frame) {
    for (int marker = 0; marker < 39; ++marker) partial.At(frame, marker) = take.markers.At(frame, marker);
  }
  const TakeSolution solution = SolveTake(model, partial, {});
  EXPECT_EQ(solution.report.missing_markers, (std::vector<std::string>{"RWRB", "RFIN"}));
}

// Each option out of range is an error naming it.
TEST(IkOptionsTest, OptionsOutOfRangeAreErrorsNamingThem) {
  struct Case {
    std::function<void(IkOptions&)> spoil;
    const char* name;
  };
  const std::vector<Case> cases = {
      {[](IkOptions& o) { o.loss_scale_m = 0.0; }, "loss_scale_m"},
      {[](IkOptions& o) { o.smoothness_m_per_rad = -1.0; }, "smoothness_m_per_rad"},
      {[](IkOptions& o) { o.smoothing_m_per_rad = -0.01; }, "smoothing_m_per_rad"},
      {[](IkOptions& o) { o.smoothing_sweeps = 0; }, "smoothing_sweeps"},
      {[](IkOptions& o) { o.limit_m_per_rad = std::numeric_limits<double>::quiet_NaN(); }, "limit_m_per_rad"},
      {[](IkOptions& o) { o.chunk_frames = 0; }, "chunk_frames"},
      {[](IkOptions& o) { o.warmup_frames = -1; }, "warmup_frames"},
      {[](IkOptions& o) { o.poor_cold_start_rms_m = 0.0; }, "poor_cold_start_rms_m"},
      {[](IkOptions& o) { o.cold_start_search_frames = -1; }, "cold_start_search_frames"},
      {[](IkOptions& o) { o.min_marker_fraction = 1.5; }, "min_marker_fraction"},
  };
  EXPECT_NO_THROW(IkOptions{}.Check());
  for (const Case& c : cases) {
    IkOptions options;
    c.spoil(options);
    try {
      options.Check();
      ADD_FAILURE() << c.name << " was accepted";
    } catch (const core::Error& error) {
      EXPECT_NE(std::string(error.what()).find(c.name), std::string::npos) << error.what();
    }
  }
}

}  // namespace
}  // namespace opticap::solve
