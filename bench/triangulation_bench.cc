// Correspondence and triangulation of one frame (triangulate/reconstruct_frame.h)
// against the brute-force baseline (all camera pairs, all blob pairs, DLT,
// support counted over every blob; triangulate/brute_force_reconstruct.h) in
// the same run, on the same frames.
//
// - walk: the default synthetic walk (synthetic/scene.h: 8 cameras,
//   1280×1024, 41 markers, body and marker occlusion, ghosts), 120 frames.
//   Centroids are the projections of the marker centres (truth_2d) with
//   0.03 px of Gaussian noise, plus the scene's ghost spots. With
//   predictions, each marker is predicted at constant velocity from its two
//   previous true positions, as a tracker would.
// - scaling: N markers uniform in a 2×2×2 m volume seen by a ring of C
//   cameras (synthetic/rig_generator.h), no occlusion (every marker seen by
//   every camera whose image holds it), 0.03 px noise; predictions are the
//   true positions moved by 2 mm of noise.
// Counters: frames/s, and points per frame.
//
// usage: triangulation_bench [--benchmark_*]

#include <cmath>
#include <map>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "baseline_ratio.h"
#include "opticap/core/observation.h"
#include "opticap/core/rig.h"
#include "opticap/synthetic/rig_generator.h"
#include "opticap/synthetic/seeded_random.h"
#include "synthetic_takes.h"
#include "opticap/triangulate/brute_force_reconstruct.h"
#include "opticap/triangulate/prepared_rig.h"
#include "opticap/triangulate/reconstruct_frame.h"

namespace {

namespace synthetic = opticap::synthetic;
namespace triangulate = opticap::triangulate;
using opticap::core::CameraFrame;
using opticap::core::Rig;

struct BenchFrames {
  Rig rig;
  std::vector<std::vector<CameraFrame>> frames;        // [frame][camera]
  std::vector<std::vector<Eigen::Vector3d>> predictions;  // [frame][marker]
};

BenchFrames MakeWalk() {
  opticap::bench::SyntheticTake take = opticap::bench::MakeWalkTake({.frame_count = 122, .first_frame = 2});
  BenchFrames out;
  out.rig = std::move(take.rig);
  out.frames = std::move(take.frames);
  const auto& markers = take.markers_in_world;
  for (std::size_t f = 2; f < markers.size(); ++f) {
    std::vector<Eigen::Vector3d> predicted;
    for (std::size_t m = 0; m < markers[f].size(); ++m) {
      predicted.push_back(2.0 * markers[f - 1][m] - markers[f - 2][m]);  // constant velocity
    }
    out.predictions.push_back(std::move(predicted));
  }
  return out;
}

BenchFrames MakeScaling(int marker_count, int camera_count) {
  synthetic::RigOptions rig_options;
  rig_options.camera_count = camera_count;
  BenchFrames out;
  out.rig = synthetic::GenerateRig(rig_options, 7);
  synthetic::SeededRandom random(static_cast<std::uint64_t>(marker_count * 1000 + camera_count));
  constexpr int kFrames = 8;
  for (int f = 0; f < kFrames; ++f) {
    const std::vector<Eigen::Vector3d> points = opticap::bench::RandomPointsInCube(marker_count, random);
    out.frames.push_back(opticap::bench::ObserveWithoutOcclusion(out.rig, points, f, random));
    std::vector<Eigen::Vector3d> predicted;
    for (const Eigen::Vector3d& p : points) {
      predicted.push_back(p + 0.002 * Eigen::Vector3d(random.Normal(), random.Normal(), random.Normal()));
    }
    out.predictions.push_back(std::move(predicted));
  }
  return out;
}

const BenchFrames& Walk() {
  static const BenchFrames walk = MakeWalk();
  return walk;
}

const BenchFrames& Scaling(int marker_count, int camera_count) {
  static std::map<std::pair<int, int>, BenchFrames> cache;
  const std::pair<int, int> key(marker_count, camera_count);
  auto found = cache.find(key);
  if (found == cache.end()) found = cache.emplace(key, MakeScaling(marker_count, camera_count)).first;
  return found->second;
}

enum class Method { kFast, kFastPredicted, kBruteForce };

void Run(benchmark::State& state, const BenchFrames& data, Method method) {
  const triangulate::PreparedRig rig(data.rig);
  const triangulate::TriangulationOptions options;
  triangulate::FrameReconstructionWorkspace workspace;
  std::size_t f = 0;
  std::size_t points = 0;
  for (auto _ : state) {
    const std::vector<CameraFrame>& frames = data.frames[f];
    triangulate::FramePoints result;
    switch (method) {
      case Method::kFast:
        result = triangulate::ReconstructFrame(rig, frames, {}, options, &workspace);
        break;
      case Method::kFastPredicted:
        result = triangulate::ReconstructFrame(rig, frames, data.predictions[f], options, &workspace);
        break;
      case Method::kBruteForce:
        result = triangulate::BruteForceReconstructFrame(rig, frames, options);
        break;
    }
    points += result.points.size();
    benchmark::DoNotOptimize(result);
    f = (f + 1) % data.frames.size();
  }
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["points"] = static_cast<double>(points) / static_cast<double>(state.iterations());
}

void BM_ReconstructFrame(benchmark::State& state) { Run(state, Walk(), Method::kFast); }
void BM_ReconstructFramePredicted(benchmark::State& state) { Run(state, Walk(), Method::kFastPredicted); }
void BM_BruteForceReconstructFrame(benchmark::State& state) { Run(state, Walk(), Method::kBruteForce); }

// Arguments: markers, cameras.
void BM_ScalingReconstructFrame(benchmark::State& state) {
  Run(state, Scaling(static_cast<int>(state.range(0)), static_cast<int>(state.range(1))), Method::kFast);
}
void BM_ScalingReconstructFramePredicted(benchmark::State& state) {
  Run(state, Scaling(static_cast<int>(state.range(0)), static_cast<int>(state.range(1))), Method::kFastPredicted);
}
void BM_ScalingBruteForce(benchmark::State& state) {
  Run(state, Scaling(static_cast<int>(state.range(0)), static_cast<int>(state.range(1))), Method::kBruteForce);
}

BENCHMARK(BM_ReconstructFrame)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ReconstructFramePredicted)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BruteForceReconstructFrame)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ScalingReconstructFrame)
    ->ArgsProduct({{41, 100, 200}, {4, 8, 16, 32}})
    ->ArgNames({"markers", "cameras"})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ScalingReconstructFramePredicted)
    ->ArgsProduct({{41, 100, 200}, {4, 8, 16, 32}})
    ->ArgNames({"markers", "cameras"})
    ->Unit(benchmark::kMicrosecond);
// The baseline grows as cameras² × markers² × cameras: only the small cases.
BENCHMARK(BM_ScalingBruteForce)
    ->ArgsProduct({{41}, {4, 8}})
    ->ArgNames({"markers", "cameras"})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  Walk();  // built before timing
  opticap::bench::BaselineRatioReporter reporter;
  reporter.AddRatio("BM_ReconstructFrame", "BM_BruteForceReconstructFrame");
  reporter.AddRatio("BM_ReconstructFramePredicted", "BM_BruteForceReconstructFrame",
                    "well under 0.3 ms per frame with predictions");
  for (const char* cameras : {"4", "8"}) {
    reporter.AddRatio(std::string("BM_ScalingReconstructFrame/markers:41/cameras:") + cameras,
                      std::string("BM_ScalingBruteForce/markers:41/cameras:") + cameras);
  }
  return opticap::bench::RunWithRatios(argc, argv, reporter);
}
