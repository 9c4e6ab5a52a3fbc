// Inverse kinematics of the CMU 41-marker template (solve/pose_solver.h):
// frames solved warm-started from the previous frame, against the same
// frames solved from a cold start (initial_pose.h) in the same run, and a
// whole take (solve/take_solver.h) on 1, 2 and 4 threads.
//
// Take: the built-in synthetic walk of the cmu41 subject, 240 frames at
// 120 Hz, markers where forward kinematics puts them plus 0.5 mm of
// Gaussian noise per coordinate. Counters: frames/s, iterations per frame.
//
// usage: ik_bench [--benchmark_*]

#include <numbers>
#include <string>
#include <vector>

#include "baseline_ratio.h"
#include "opticap/core/body_template.h"
#include "opticap/solve/marker_binding.h"
#include "opticap/solve/pose_solver.h"
#include "opticap/solve/skeleton_model.h"
#include "opticap/solve/take_solver.h"
#include "opticap/synthetic/procedural_motion.h"
#include "opticap/synthetic/seeded_random.h"
#include "opticap/synthetic/subject_pose.h"

namespace {

namespace solve = opticap::solve;
namespace synthetic = opticap::synthetic;

struct Walk {
  opticap::core::BodyTemplate subject = opticap::core::BuiltInBodyTemplate("cmu41");
  solve::SkeletonModel model{subject};
  opticap::core::MarkerTrajectories take;
  std::vector<solve::FrameMarkers> frames;
};

const Walk& TheWalk() {
  static const Walk walk = [] {
    Walk built;
    synthetic::ProceduralMotionOptions motion;
    motion.frame_count = 240;
    built.take = synthetic::MarkerTrajectoriesFromMotion(built.subject,
                                                         synthetic::MakeProceduralMotion(built.subject, motion));
    synthetic::SeededRandom random(1);
    for (int frame = 0; frame < built.take.FrameCount(); ++frame) {
      for (int marker = 0; marker < built.take.MarkerCount(); ++marker) {
        for (int axis = 0; axis < 3; ++axis) built.take.At(frame, marker).p_in_world[axis] += random.Normal(0.0, 0.0005);
      }
    }
    const solve::MarkerBinding binding = solve::BindMarkers(built.model, built.take);
    built.frames.resize(built.take.FrameCount());
    for (int frame = 0; frame < built.take.FrameCount(); ++frame) {
      solve::FrameMarkersOf(built.take, binding, frame, built.frames[frame]);
    }
    return built;
  }();
  return walk;
}

// Warm: as SolveTake does, from the previous frame's pose (the take wraps
// round from its last frame to its first, which starts cold).
void SolveFrames(benchmark::State& state, bool warm) {
  const Walk& walk = TheWalk();
  solve::PoseSolver solver(walk.model, {});
  std::vector<double> parameters;
  std::size_t frame = 0;
  long long iterations = 0;
  for (auto _ : state) {
    const bool cold = frame == 0 || !warm;
    const solve::PoseFit fit = solver.Solve(walk.frames[frame], !cold, parameters);
    iterations += fit.iterations;
    frame = (frame + 1) % walk.frames.size();
  }
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["iterations"] = static_cast<double>(iterations) / static_cast<double>(state.iterations());
}

void BM_WarmStartFrame(benchmark::State& state) { SolveFrames(state, true); }
void BM_ColdStartFrame(benchmark::State& state) { SolveFrames(state, false); }

void BM_SolveTake(benchmark::State& state) {
  const Walk& walk = TheWalk();
  solve::IkOptions options;
  options.threads = static_cast<int>(state.range(0));
  options.chunk_frames = 60;
  for (auto _ : state) benchmark::DoNotOptimize(solve::SolveTake(walk.model, walk.take, options));
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations() * walk.take.FrameCount()),
                                                  benchmark::Counter::kIsRate);
}

// The same take smoothed (`opticap solve --smooth 0.6`, 10 sweeps) on one
// thread: what the sweeps cost beside BM_SolveTake/threads:1.
void BM_SolveTakeSmoothed(benchmark::State& state) {
  const Walk& walk = TheWalk();
  solve::IkOptions options;
  options.threads = 1;
  options.chunk_frames = 60;
  options.smoothing_m_per_rad = 0.6e-3 * 180.0 / std::numbers::pi;
  for (auto _ : state) benchmark::DoNotOptimize(solve::SolveTake(walk.model, walk.take, options));
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations() * walk.take.FrameCount()),
                                                  benchmark::Counter::kIsRate);
}

BENCHMARK(BM_WarmStartFrame)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ColdStartFrame)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SolveTake)->ArgName("threads")->Arg(1)->Arg(2)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SolveTakeSmoothed)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  TheWalk();  // built before timing
  opticap::bench::BaselineRatioReporter reporter;
  reporter.AddRatio("BM_WarmStartFrame", "BM_ColdStartFrame", "at least 1000 frames/s warm");
  reporter.AddRatio("BM_SolveTake/threads:2/real_time", "BM_SolveTake/threads:1/real_time");
  reporter.AddRatio("BM_SolveTakeSmoothed/real_time", "BM_SolveTake/threads:1/real_time");
  return opticap::bench::RunWithRatios(argc, argv, reporter);
}
