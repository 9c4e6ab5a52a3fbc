// A whole take from centroids to labelled trajectories
// (triangulate/take_reconstruction.h): per frame, correspondence and
// triangulation guided by the tracker's predictions, then tracking
// (TakeReconstructor::AddFrame); at the end, labelling against the cmu41
// template and gap filling (Finish), amortised over the take's frames. The
// baseline, in the same run on the same take, replaces ReconstructFrame by
// BruteForceReconstructFrame (all camera pairs, all blob pairs, DLT; no
// predictions), with the same tracking, labelling and gap filling.
//
// - walk: the default synthetic walk (bench/synthetic_takes.h: 8 cameras,
//   41 markers, body and marker occlusion, ghosts, 0.03 px noise), its 240
//   frames (2 s at 120 Hz).
// - split of the walk: the frame stage alone (ReconstructFrame with the
//   predictions the tracker gave in a run of the pipeline), the tracking
//   alone (Tracker::Predict and Update with the points of that run, then
//   Tracker::Finish), Finish alone (track ends, labelling, gap filling).
// - scaling with the take's length: the walk for 120 to 960 frames (the
//   labelling could cost more per frame in a longer take).
// - scaling with cameras: the walk seen by 4 to 32 cameras, labelled.
// - scaling with markers and cameras: the rotating cloud (synthetic_takes.h;
//   41 to 200 markers, 4 to 32 cameras, 120 frames, no occlusion, no
//   ghosts), unlabelled (Finish(nullptr)): no template fits random markers.
// Every benchmark iterates over whole takes. Counters: frames/s (CPU time),
// columns of the take, labelled columns (walk), tracks kept.
//
// usage: reconstruction_pipeline_bench [--benchmark_*]
//        (--benchmark_min_time=0.1 keeps a run under a minute)

#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "baseline_ratio.h"
#include "opticap/core/cmu41_template.h"
#include "opticap/triangulate/labelling_template.h"
#include "opticap/triangulate/prepared_rig.h"
#include "opticap/triangulate/reconstruct_frame.h"
#include "opticap/triangulate/take_reconstruction.h"
#include "opticap/triangulate/tracker.h"
#include "synthetic_takes.h"

namespace {

namespace triangulate = opticap::triangulate;
using opticap::bench::SyntheticTake;
using opticap::core::CameraFrame;

constexpr int kCloudFrames = 120;

const triangulate::LabellingTemplate& Cmu41() {
  static const triangulate::LabellingTemplate labelling = [] {
    const opticap::core::BodyTemplate body = opticap::core::MakeCmu41Template();
    return triangulate::MakeLabellingTemplate(body.skeleton, body.marker_set);
  }();
  return labelling;
}

const SyntheticTake& Walk() {
  static const SyntheticTake walk = opticap::bench::MakeWalkTake();
  return walk;
}

enum class TakeKind { kWalk, kCloud };

// One take at a time besides the walk: the large ones hold tens of MB.
// marker_count is the cloud's (the walk has 41), frame_count the walk's (the
// cloud has kCloudFrames).
const SyntheticTake& ScalingTake(TakeKind kind, int marker_count, int camera_count, int frame_count = 0) {
  static std::map<std::tuple<TakeKind, int, int, int>, SyntheticTake> cache;
  const std::tuple<TakeKind, int, int, int> key(kind, marker_count, camera_count, frame_count);
  if (cache.find(key) == cache.end()) {
    cache.clear();
    cache.emplace(key, kind == TakeKind::kWalk
                           ? opticap::bench::MakeWalkTake({.frame_count = frame_count, .camera_count = camera_count})
                           : opticap::bench::MakeRotatingCloudTake(marker_count, camera_count, kCloudFrames));
  }
  return cache.at(key);
}

triangulate::TakeReconstructionOptions Options(triangulate::FrameCorrespondence correspondence) {
  triangulate::TakeReconstructionOptions options;
  options.correspondence = correspondence;
  return options;
}

void SetFrameRate(benchmark::State& state, const SyntheticTake& take) {
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations()) *
                                                      static_cast<double>(take.frames.size()),
                                                  benchmark::Counter::kIsRate);
}

triangulate::TakeReconstruction ReconstructTake(const SyntheticTake& take,
                                                const triangulate::TakeReconstructionOptions& options,
                                                const triangulate::LabellingTemplate* labelling) {
  triangulate::TakeReconstructor reconstructor(take.rig, options);
  for (const std::vector<CameraFrame>& frames : take.frames) reconstructor.AddFrame(frames);
  return reconstructor.Finish(labelling);
}

void RunTake(benchmark::State& state, const SyntheticTake& take, triangulate::FrameCorrespondence correspondence,
             const triangulate::LabellingTemplate* labelling) {
  const triangulate::TakeReconstructionOptions options = Options(correspondence);
  triangulate::TakeReconstructionReport report;
  for (auto _ : state) {
    triangulate::TakeReconstruction result = ReconstructTake(take, options, labelling);
    benchmark::DoNotOptimize(result.take);
    report = std::move(result.report);
  }
  SetFrameRate(state, take);
  state.counters["columns"] = report.markers;
  if (labelling != nullptr) state.counters["labelled"] = report.labelled_markers;
  state.counters["tracks"] = static_cast<double>(report.tracking.tracks_kept);
}

// What one run of the pipeline saw per frame: the tracker's predictions and
// the points found with them, as TakeReconstructor::AddFrame does it.
struct RecordedRun {
  std::vector<std::vector<Eigen::Vector3d>> predictions_in_world;
  std::vector<triangulate::FramePoints> points;
};

triangulate::TrackerOptions TrackerOptionsOf(const SyntheticTake& take) {
  triangulate::TrackerOptions options = triangulate::TakeReconstructionOptions().tracking;
  options.rate_hz = take.rig.frame_rate_hz;
  return options;
}

const RecordedRun& WalkRun() {
  static const RecordedRun run = [] {
    const SyntheticTake& take = Walk();
    const triangulate::PreparedRig rig(take.rig);
    const triangulate::TriangulationOptions options;
    triangulate::Tracker tracker(TrackerOptionsOf(take));
    triangulate::FrameReconstructionWorkspace workspace;
    RecordedRun out;
    for (const std::vector<CameraFrame>& frames : take.frames) {
      const std::span<const Eigen::Vector3d> predictions = tracker.Predict(frames.front().frame);
      out.predictions_in_world.emplace_back(predictions.begin(), predictions.end());
      out.points.push_back(triangulate::ReconstructFrame(rig, frames, predictions, options, &workspace));
      tracker.Update(out.points.back());
    }
    return out;
  }();
  return run;
}

void BM_WalkTake(benchmark::State& state) {
  RunTake(state, Walk(), triangulate::FrameCorrespondence::kGuided, &Cmu41());
}
void BM_WalkTakeBruteForce(benchmark::State& state) {
  RunTake(state, Walk(), triangulate::FrameCorrespondence::kBruteForce, &Cmu41());
}

// The split of BM_WalkTake.
void BM_WalkFrameStage(benchmark::State& state) {
  const SyntheticTake& take = Walk();
  const RecordedRun& run = WalkRun();
  const triangulate::PreparedRig rig(take.rig);
  const triangulate::TriangulationOptions options;
  triangulate::FrameReconstructionWorkspace workspace;
  for (auto _ : state) {
    for (std::size_t f = 0; f < take.frames.size(); ++f) {
      triangulate::FramePoints points =
          triangulate::ReconstructFrame(rig, take.frames[f], run.predictions_in_world[f], options, &workspace);
      benchmark::DoNotOptimize(points);
    }
  }
  SetFrameRate(state, take);
}

void BM_WalkTracking(benchmark::State& state) {
  const SyntheticTake& take = Walk();
  const RecordedRun& run = WalkRun();
  const triangulate::TrackerOptions options = TrackerOptionsOf(take);
  for (auto _ : state) {
    triangulate::Tracker tracker(options);
    for (const triangulate::FramePoints& points : run.points) {
      benchmark::DoNotOptimize(tracker.Predict(points.frame));
      tracker.Update(points);
    }
    std::vector<triangulate::Track> tracks = tracker.Finish();
    benchmark::DoNotOptimize(tracks);
  }
  SetFrameRate(state, take);
}

void BM_WalkFinish(benchmark::State& state) {
  const SyntheticTake& take = Walk();
  const triangulate::TakeReconstructionOptions options = Options(triangulate::FrameCorrespondence::kGuided);
  for (auto _ : state) {
    state.PauseTiming();
    auto reconstructor = std::make_unique<triangulate::TakeReconstructor>(take.rig, options);
    for (const std::vector<CameraFrame>& frames : take.frames) reconstructor->AddFrame(frames);
    state.ResumeTiming();
    triangulate::TakeReconstruction result = reconstructor->Finish(&Cmu41());
    benchmark::DoNotOptimize(result.take);
  }
  SetFrameRate(state, take);
}

// Argument: frames of the take (the walk goes on at the same pace).
void BM_WalkTakeFrames(benchmark::State& state) {
  RunTake(state, ScalingTake(TakeKind::kWalk, 41, 8, static_cast<int>(state.range(0))),
          triangulate::FrameCorrespondence::kGuided, &Cmu41());
}

// Argument: cameras.
void BM_WalkTakeCameras(benchmark::State& state) {
  RunTake(state, ScalingTake(TakeKind::kWalk, 41, static_cast<int>(state.range(0))),
          triangulate::FrameCorrespondence::kGuided, &Cmu41());
}

// Arguments: markers, cameras.
void BM_CloudTake(benchmark::State& state) {
  RunTake(state, ScalingTake(TakeKind::kCloud, static_cast<int>(state.range(0)), static_cast<int>(state.range(1))),
          triangulate::FrameCorrespondence::kGuided, nullptr);
}
void BM_CloudTakeBruteForce(benchmark::State& state) {
  RunTake(state, ScalingTake(TakeKind::kCloud, static_cast<int>(state.range(0)), static_cast<int>(state.range(1))),
          triangulate::FrameCorrespondence::kBruteForce, nullptr);
}

BENCHMARK(BM_WalkTake)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WalkTakeBruteForce)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WalkFrameStage)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WalkTracking)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WalkFinish)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WalkTakeFrames)->ArgsProduct({{120, 240, 480, 960}})->ArgNames({"frames"})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WalkTakeCameras)->ArgsProduct({{4, 8, 16, 32}})->ArgNames({"cameras"})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CloudTake)
    ->ArgsProduct({{41, 100, 200}, {4, 8, 16, 32}})
    ->ArgNames({"markers", "cameras"})
    ->Unit(benchmark::kMillisecond);
// The baseline grows as cameras² × markers² × cameras: only the small cases.
BENCHMARK(BM_CloudTakeBruteForce)
    ->ArgsProduct({{41}, {4, 8}})
    ->ArgNames({"markers", "cameras"})
    ->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  WalkRun();  // the walk and its recorded run, built before timing
  Cmu41();
  opticap::bench::BaselineRatioReporter reporter;
  reporter.AddRatio("BM_WalkTake", "BM_WalkTakeBruteForce", "at least 2000 frames/s for BM_WalkTake");
  for (const char* cameras : {"4", "8"}) {
    reporter.AddRatio(std::string("BM_CloudTake/markers:41/cameras:") + cameras,
                      std::string("BM_CloudTakeBruteForce/markers:41/cameras:") + cameras);
  }
  return opticap::bench::RunWithRatios(argc, argv, reporter);
}
