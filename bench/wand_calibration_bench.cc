// Wand calibration of a rig (calib/wand_calibration.h) on one thread: the
// bundle adjustment of every camera pose and wand frame from the wand
// observations (found beforehand, not timed), with and without the pose
// covariance, and how it grows with cameras (4, 8, 16, 32) and frames (300,
// 600, 1200, 2400). Also the wand's detection in every camera frame.
//
// Scene: synthetic/rig_generator.h rig (seed 1) of C cameras around the
// default 4×4×2.5 m volume, the 3-marker wand waved for F frames
// (synthetic/wand.h, seed 1), each marker projected where visible with
// 0.1 px of Gaussian noise, up to 2 ghost blobs per camera frame, 3 % of
// camera frames with a marker hidden and 1 % with a wrong wand.
// Goal: 8 cameras × 1200 frames in at most 2 s.
// Counters: camera frames with the wand, solver iterations.
//
// usage: wand_calibration_bench [--benchmark_*]

#include <map>
#include <utility>
#include <vector>

#include "../calib/src/wand_test_scene.h"
#include "baseline_ratio.h"
#include "opticap/calib/wand_calibration.h"
#include "opticap/calib/wand_detection.h"
#include "opticap/synthetic/rig_generator.h"
#include "opticap/synthetic/seeded_random.h"
#include "opticap/synthetic/wand.h"

namespace {

namespace calib = opticap::calib;
namespace core = opticap::core;
namespace synthetic = opticap::synthetic;

struct WandScene {
  std::vector<core::Camera> cameras;
  core::CalibrationWand wand;
  std::vector<core::CameraFrame> frames;
  std::vector<calib::WandObservation> observations;
};

const WandScene& SceneOf(int camera_count, int frame_count) {
  static std::map<std::pair<int, int>, WandScene> scenes;
  const auto key = std::pair(camera_count, frame_count);
  auto found = scenes.find(key);
  if (found != scenes.end()) return found->second;
  WandScene scene;
  synthetic::RigOptions rig_options;
  rig_options.camera_count = camera_count;
  const core::Rig rig = synthetic::GenerateRig(rig_options, 1);
  scene.cameras = calib::test_scene::WithoutPoses(rig);
  scene.wand = calib::test_scene::ToCalibrationWand(synthetic::MakeWand3());
  synthetic::WandWaveOptions wave;
  wave.frame_count = frame_count;
  synthetic::SeededRandom random(1);
  const core::MarkerTrajectories trajectories = synthetic::WaveWand(synthetic::MakeWand3(), wave, random);
  calib::test_scene::ImagingOptions imaging;
  imaging.wrong_fraction = 0.01;
  scene.frames = calib::test_scene::ImagePoints(rig, calib::test_scene::PointsOf(trajectories), imaging, 101).frames;
  scene.observations = calib::DetectWand(scene.cameras, scene.wand, scene.frames).observations;
  return scenes.emplace(key, std::move(scene)).first->second;
}

void RunCalibration(benchmark::State& state, int camera_count, int frame_count, bool covariance) {
  const WandScene& scene = SceneOf(camera_count, frame_count);
  calib::WandCalibrationOptions options;
  options.threads = 1;
  options.compute_covariance = covariance;
  int iterations = 0;
  for (auto _ : state) {
    const calib::WandCalibrationReport report =
        calib::CalibrateWandObservations(scene.cameras, scene.wand, scene.observations, options);
    iterations = report.iterations;
    benchmark::DoNotOptimize(report.cameras.data());
  }
  state.counters["wand views"] = static_cast<double>(scene.observations.size());
  state.counters["iterations"] = iterations;
}

void BM_WandCalibration(benchmark::State& state) {
  RunCalibration(state, static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), true);
}

void BM_WandBundleAdjustment(benchmark::State& state) {
  RunCalibration(state, static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), false);
}

void BM_WandDetection(benchmark::State& state) {
  const WandScene& scene = SceneOf(8, 1200);
  for (auto _ : state)
    benchmark::DoNotOptimize(calib::DetectWand(scene.cameras, scene.wand, scene.frames).observations.data());
  state.counters["camera frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * scene.frames.size()), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_WandCalibration)
    ->ArgNames({"cameras", "frames"})
    ->Args({8, 1200})
    ->Args({4, 1200})
    ->Args({16, 1200})
    ->Args({32, 1200})
    ->Args({8, 300})
    ->Args({8, 600})
    ->Args({8, 2400})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_WandBundleAdjustment)
    ->ArgNames({"cameras", "frames"})
    ->Args({8, 1200})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_WandDetection)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  opticap::bench::BaselineRatioReporter reporter;
  reporter.AddRatio("BM_WandCalibration/cameras:8/frames:1200/real_time",
                    "BM_WandBundleAdjustment/cameras:8/frames:1200/real_time");
  reporter.AddRatio("BM_WandCalibration/cameras:16/frames:1200/real_time",
                    "BM_WandCalibration/cameras:8/frames:1200/real_time");
  reporter.AddRatio("BM_WandCalibration/cameras:8/frames:2400/real_time",
                    "BM_WandCalibration/cameras:8/frames:1200/real_time");
  return opticap::bench::RunWithRatios(argc, argv, reporter);
}
