#include "opticap/solve/take_solver.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <thread>

#include "opticap/core/error.h"
#include "opticap/solve/pose_solver.h"

namespace opticap::solve {
namespace {

// Per marker, the sum of squared errors, count and max over solved frames.
struct MarkerTally {
  double sum_squares = 0.0;
  int samples = 0;
  double max_m = 0.0;
};

// A cold start of a chunk's warm-up: its frame and pose.
struct ColdStart {
  int frame = -1;  // -1: no frame searched had enough markers
  PoseFit fit;
  std::vector<double> parameters;
};

// The cold start a chunk's warm-up begins from: at `first`, or, when that
// fit is poor (IkOptions::poor_cold_start_rms_m), at the nearest frame
// stepping by `step` (up to cold_start_search_frames further, within the
// take) whose fit is not, else the best fitting frame searched. Frames
// with too few markers are passed over.
ColdStart FindColdStart(const SkeletonModel& model, const core::MarkerTrajectories& take,
                        const MarkerBinding& binding, const IkOptions& options, int first, int step,
                        PoseSolver& solver, FrameMarkers& markers) {
  ColdStart best;
  ColdStart candidate;
  for (int searched = 0; searched <= options.cold_start_search_frames; ++searched) {
    const int frame = first + step * searched;
    if (frame < 0 || frame >= take.FrameCount()) break;
    FrameMarkersOf(take, binding, frame, markers);
    if (!options.EnoughMarkers(markers.SeenCount(), model.MarkerCount())) continue;
    candidate.frame = frame;
    candidate.fit = solver.Solve(markers, /*warm_start=*/false, candidate.parameters);
    if (best.frame < 0 || candidate.fit.rms_m < best.fit.rms_m) std::swap(best, candidate);
    if (best.fit.rms_m <= options.poor_cold_start_rms_m) break;
  }
  return best;
}

// The order in which a chunk [begin, end) visits frames after its cold
// start: the rest of its warm-up, then its own frames. A chunk's warm-up
// starts cold `warmup_frames` before it (or further back, FindColdStart);
// the take's first chunk's starts after its first frame (or further on)
// and runs backward to frame 1, so that frame 0 too is warm-started and
// held by the smoothness to its neighbour.
std::vector<int> ChunkFrameOrder(int begin, int end, int cold_start_frame) {
  std::vector<int> order;
  if (begin == 0) {
    for (int frame = cold_start_frame - 1; frame >= 1; --frame) order.push_back(frame);
  } else {
    for (int frame = cold_start_frame + 1; frame < begin; ++frame) order.push_back(frame);
  }
  for (int frame = begin; frame < end; ++frame) order.push_back(frame);
  return order;
}

// Writes a solved frame's fit into the report and the marker errors.
void RecordFit(const PoseFit& fit, const PoseSolver& solver, FrameSolveReport& report,
               std::vector<double>& marker_errors) {
  report.rms_m = fit.rms_m;
  report.max_m = fit.max_m;
  report.iterations += fit.iterations;
  report.converged = fit.converged;
  marker_errors = solver.MarkerErrors();
}

// The frames [begin, end) of one chunk, solved after their warm-up
// (ChunkFrameOrder). Writes only its own frames.
void SolveChunk(const SkeletonModel& model, const core::MarkerTrajectories& take, const MarkerBinding& binding,
                const IkOptions& options, int begin, int end, PoseSolver& solver, TakeSolution& solution,
                std::vector<std::vector<double>>& marker_errors) {
  FrameMarkers markers(model.MarkerCount());
  const ColdStart cold =
      begin == 0 ? FindColdStart(model, take, binding, options, std::min(options.warmup_frames, end - 1), +1, solver,
                                 markers)
                 : FindColdStart(model, take, binding, options, std::max(0, begin - options.warmup_frames), -1,
                                 solver, markers);
  std::vector<double> parameters = cold.parameters;
  int last_solved = cold.frame;
  const std::vector<int> order = ChunkFrameOrder(begin, end, cold.frame >= 0 ? cold.frame : begin);
  const std::size_t first_own = order.size() - static_cast<std::size_t>(end - begin);
  for (std::size_t step = 0; step < order.size(); ++step) {
    const int frame = order[step];
    FrameMarkersOf(take, binding, frame, markers);
    const bool own = step >= first_own;
    if (!options.EnoughMarkers(markers.SeenCount(), model.MarkerCount())) {
      if (own) {
        solution.report.frames[frame].outcome = FrameOutcome::kInterpolated;
        solution.report.frames[frame].markers_seen = markers.SeenCount();
      }
      continue;
    }
    const bool warm = last_solved >= 0 && std::abs(frame - last_solved) <= options.max_warm_gap_frames;
    // From the previous frame's pose: a constant-velocity prediction would
    // double the previous frames' noise in what the smoothness pulls toward.
    const PoseFit fit = solver.Solve(markers, warm, parameters);
    last_solved = frame;
    if (!own) continue;
    FrameSolveReport& report = solution.report.frames[frame];
    report.outcome = FrameOutcome::kSolved;
    report.markers_seen = markers.SeenCount();
    report.cold_start = fit.cold_start;
    RecordFit(fit, solver, report, marker_errors[frame]);
    solution.parameters[frame] = parameters;
  }
}

// Runs work(solver, chunk) for every chunk index below chunk_count on
// `threads` threads, each with its own PoseSolver of `options`; rethrows the
// first failure once every thread has stopped.
template <typename Work>
void ForEachChunk(const SkeletonModel& model, const IkOptions& options, int chunk_count, int threads,
                  const Work& work) {
  std::atomic<int> next_chunk{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  const auto run = [&] {
    try {
      PoseSolver solver(model, options);
      for (int chunk = next_chunk++; chunk < chunk_count; chunk = next_chunk++) work(solver, chunk);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      next_chunk = chunk_count;
    }
  };
  if (threads == 1) {
    run();
  } else {
    std::vector<std::thread> pool;
    for (int i = 0; i < threads; ++i) pool.emplace_back(run);
    for (std::thread& thread : pool) thread.join();
  }
  if (failure) std::rethrow_exception(failure);
}

// A chunk's own fit must beat the previous chunk's continuation by this
// much RMS to keep a frame (MendSeam): in the same basin the two differ by
// far less, across basins by tens of millimetres.
constexpr double kSeamMarginM = 0.001;

// Where a seam's continuation starts: the last solved frame before a
// chunk, and its pose as the forward solve left it.
struct SeamStart {
  int frame = -1;  // -1: no solved frame before the chunk
  std::vector<double> parameters;
};

SeamStart SeamStartBefore(const TakeSolution& solution, int begin) {
  SeamStart start;
  for (int frame = begin - 1; frame >= 0; --frame) {
    if (solution.report.frames[frame].outcome != FrameOutcome::kSolved) continue;
    start.frame = frame;
    start.parameters = solution.parameters[frame];
    break;
  }
  return start;
}

// The frames from the start of chunk [begin, end), solved again warm from
// `start` (taken before any seam is mended, so that chunks mend in any
// order alike), for as long as that continuation fits better than what the
// chunk found: a chunk whose warm-up fell into a wrong basin that its cold
// start did not show takes the motion the frames before it lead to. Stops
// at the first frame where the chunk's own fit is as good. Writes only its
// own frames; returns how many it replaced.
int MendSeam(const SkeletonModel& model, const core::MarkerTrajectories& take, const MarkerBinding& binding,
             const IkOptions& options, int begin, int end, SeamStart start, PoseSolver& solver,
             TakeSolution& solution, std::vector<std::vector<double>>& marker_errors) {
  if (start.frame < 0) return 0;
  int from = start.frame;
  std::vector<double>& parameters = start.parameters;
  FrameMarkers markers(model.MarkerCount());
  int mended = 0;
  for (int frame = begin; frame < end; ++frame) {
    FrameSolveReport& report = solution.report.frames[frame];
    if (report.outcome != FrameOutcome::kSolved) continue;
    if (frame - from > options.max_warm_gap_frames) break;
    FrameMarkersOf(take, binding, frame, markers);
    const PoseFit fit = solver.Solve(markers, /*warm_start=*/true, parameters);
    if (!(fit.rms_m < report.rms_m - kSeamMarginM)) break;
    solution.parameters[frame] = parameters;
    RecordFit(fit, solver, report, marker_errors[frame]);
    from = frame;
    ++mended;
  }
  return mended;
}

// One sweep of the two-sided smoothing (IkOptions::smoothing_m_per_rad)
// over the frames [begin, end) of one chunk, forward or backward: each
// solved frame is solved again from, and pulled toward, the midpoint of its
// neighbours (at the take's ends, its one neighbour, at half the cost: the
// gradient of Σ_t ½ (w · |change from t−1 to t|)² with respect to one
// frame). Neighbours within the chunk are read as this sweep leaves them,
// those outside it from `before` (the motion before the sweep), so that the
// result does not depend on the order in which chunks run. Writes only its
// own frames.
void SmoothChunk(const SkeletonModel& model, const core::MarkerTrajectories& take, const MarkerBinding& binding,
                 int begin, int end, bool forward, const std::vector<std::vector<double>>& before,
                 PoseSolver& solver, TakeSolution& solution, std::vector<std::vector<double>>& marker_errors) {
  const int frame_count = static_cast<int>(before.size());
  const auto neighbour = [&](int frame) -> const std::vector<double>& {
    return frame >= begin && frame < end ? solution.parameters[frame] : before[frame];
  };
  FrameMarkers markers(model.MarkerCount());
  std::vector<double> parameters;
  for (int step = 0; step < end - begin; ++step) {
    const int frame = forward ? begin + step : end - 1 - step;
    FrameSolveReport& report = solution.report.frames[frame];
    const bool has_previous = frame > 0;
    const bool has_next = frame + 1 < frame_count;
    if (report.outcome != FrameOutcome::kSolved || (!has_previous && !has_next)) continue;
    // The pull toward the midpoint stands for the two changes, to the frame
    // before and to the frame after: √2 times one change's weight.
    double scale = 1.0;
    if (has_previous && has_next) {
      parameters = InterpolatedParameters(model, neighbour(frame - 1), neighbour(frame + 1), 0.5);
      scale = std::sqrt(2.0);
    } else {
      parameters = neighbour(has_previous ? frame - 1 : frame + 1);
    }
    FrameMarkersOf(take, binding, frame, markers);
    const PoseFit fit = solver.Solve(markers, /*warm_start=*/true, parameters, scale);
    solution.parameters[frame] = parameters;
    RecordFit(fit, solver, report, marker_errors[frame]);
  }
}

void InterpolateUnsolved(const SkeletonModel& model, TakeSolution& solution) {
  const int frame_count = static_cast<int>(solution.parameters.size());
  std::vector<int> solved;
  for (int frame = 0; frame < frame_count; ++frame) {
    if (solution.report.frames[frame].outcome == FrameOutcome::kSolved) solved.push_back(frame);
  }
  if (solved.empty()) throw core::Error("no frame of the take has enough markers to solve");
  std::size_t next = 0;  // index in `solved` of the first solved frame after `frame`
  for (int frame = 0; frame < frame_count; ++frame) {
    while (next < solved.size() && solved[next] <= frame) ++next;
    if (solution.report.frames[frame].outcome == FrameOutcome::kSolved) continue;
    if (next == 0) {
      solution.parameters[frame] = solution.parameters[solved.front()];
    } else if (next == solved.size()) {
      solution.parameters[frame] = solution.parameters[solved.back()];
    } else {
      const int before = solved[next - 1];
      const int after = solved[next];
      const double t = static_cast<double>(frame - before) / static_cast<double>(after - before);
      solution.parameters[frame] = InterpolatedParameters(model, solution.parameters[before], solution.parameters[after], t);
    }
  }
}

void Summarise(const SkeletonModel& model, const std::vector<std::vector<double>>& marker_errors,
               TakeSolveReport& report) {
  std::vector<MarkerTally> tallies(model.MarkerCount());
  double sum_squares = 0.0;
  long long samples = 0;
  for (std::size_t frame = 0; frame < report.frames.size(); ++frame) {
    const FrameSolveReport& frame_report = report.frames[frame];
    if (frame_report.outcome != FrameOutcome::kSolved) {
      ++report.frames_interpolated;
      continue;
    }
    ++report.frames_solved;
    if (frame_report.cold_start) ++report.cold_starts;
    for (int m = 0; m < model.MarkerCount(); ++m) {
      const double error = marker_errors[frame][m];
      if (std::isnan(error) || model.marker(m).weight <= 0.0) continue;
      tallies[m].sum_squares += error * error;
      ++tallies[m].samples;
      tallies[m].max_m = std::max(tallies[m].max_m, error);
      sum_squares += error * error;
      ++samples;
      report.max_m = std::max(report.max_m, error);
    }
  }
  report.rms_m = samples > 0 ? std::sqrt(sum_squares / static_cast<double>(samples)) : 0.0;
  for (int m = 0; m < model.MarkerCount(); ++m) {
    MarkerSolveReport marker;
    marker.name = model.marker(m).name;
    marker.samples = tallies[m].samples;
    marker.rms_m = marker.samples > 0 ? std::sqrt(tallies[m].sum_squares / marker.samples) : 0.0;
    marker.max_m = tallies[m].max_m;
    report.markers.push_back(std::move(marker));
  }
}

}  // namespace

TakeSolution SolveTake(const SkeletonModel& model, const core::MarkerTrajectories& take, const IkOptions& options) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  const MarkerBinding binding = BindMarkers(model, take);
  const int frame_count = take.FrameCount();
  if (frame_count == 0) throw core::Error("the take has no frame to solve");

  TakeSolution solution;
  solution.parameters.resize(frame_count);
  solution.report.frames.resize(frame_count);
  solution.report.missing_markers = binding.missing_markers;
  std::vector<std::vector<double>> marker_errors(frame_count);

  const int chunk_count = (frame_count + options.chunk_frames - 1) / options.chunk_frames;
  int threads = options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::clamp(threads, 1, chunk_count);
  solution.report.threads = threads;

  const auto chunk_end = [&](int begin) { return std::min(frame_count, begin + options.chunk_frames); };
  ForEachChunk(model, options, chunk_count, threads, [&](PoseSolver& solver, int chunk) {
    const int begin = chunk * options.chunk_frames;
    SolveChunk(model, take, binding, options, begin, chunk_end(begin), solver, solution, marker_errors);
  });
  if (chunk_count > 1) {
    std::vector<SeamStart> seam_starts;
    for (int chunk = 1; chunk < chunk_count; ++chunk) {
      seam_starts.push_back(SeamStartBefore(solution, chunk * options.chunk_frames));
    }
    std::atomic<int> mended{0};
    ForEachChunk(model, options, chunk_count - 1, threads, [&](PoseSolver& solver, int seam) {
      const int begin = (seam + 1) * options.chunk_frames;
      mended += MendSeam(model, take, binding, options, begin, chunk_end(begin), std::move(seam_starts[seam]), solver,
                         solution, marker_errors);
    });
    solution.report.frames_mended_at_seams = mended;
  }
  InterpolateUnsolved(model, solution);
  if (options.smoothing_m_per_rad > 0.0) {
    IkOptions smoothing = options;
    smoothing.smoothness_m_per_rad = options.smoothing_m_per_rad;
    for (int sweep = 0; sweep < options.smoothing_sweeps; ++sweep) {
      const std::vector<std::vector<double>> before = solution.parameters;
      ForEachChunk(model, smoothing, chunk_count, threads, [&](PoseSolver& solver, int chunk) {
        const int begin = chunk * options.chunk_frames;
        SmoothChunk(model, take, binding, begin, chunk_end(begin), /*forward=*/sweep % 2 == 0, before, solver,
                    solution, marker_errors);
      });
      InterpolateUnsolved(model, solution);
    }
    solution.report.smoothing_sweeps = options.smoothing_sweeps;
  }
  Summarise(model, marker_errors, solution.report);
  solution.motion.rate_hz = take.RateHz();
  solution.motion.frames.reserve(frame_count);
  for (const std::vector<double>& parameters : solution.parameters) {
    solution.motion.frames.push_back(model.PoseFromParameters(parameters));
  }
  solution.report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return solution;
}

}  // namespace opticap::solve
