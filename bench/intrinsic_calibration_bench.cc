// Intrinsic calibration of one camera (calib/intrinsic_calibration.h) from
// 20 synthetic views of the default AprilGrid (synthetic GenerateRig seed 1,
// camera 0, 1280 x 1024, GenerateBoardViews' intrinsics views, true corners
// plus 0.1 px of Gaussian noise per axis, about 3800 corners), against
// OpenCV's calibrateCamera (default flags and criteria, 5 coefficients) on
// the same corners, in the same run. Goal: CalibrateIntrinsics no slower than
// calibrateCamera, though it starts from a short calibrateCamera run and adds
// the covariance and the outlier rounds.
//
// usage: intrinsic_calibration_bench [--benchmark_*]

#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "baseline_ratio.h"
#include "opticap/calib/intrinsic_calibration.h"
#include "opticap/core/calibration_board.h"
#include "opticap/synthetic/board_poses.h"
#include "opticap/synthetic/board_rendering.h"
#include "opticap/synthetic/rig_generator.h"
#include "opticap/synthetic/seeded_random.h"

namespace {

namespace calib = opticap::calib;
namespace synthetic = opticap::synthetic;

struct Views {
  opticap::core::ImageSize image_size;
  std::vector<calib::BoardView> views;
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
};

Views MakeViews() {
  constexpr int kViews = 20;
  synthetic::RigOptions rig_options;
  rig_options.camera_count = 4;
  const opticap::core::Rig rig = synthetic::GenerateRig(rig_options, 1);
  const opticap::core::CalibrationBoard board;
  synthetic::BoardPoseOptions pose_options;
  pose_options.views_per_camera = kViews;
  pose_options.shared_views = 0;
  synthetic::SeededRandom random(1);
  const auto poses = synthetic::GenerateBoardViews(rig, board, pose_options, random);
  const auto corners = board.Corners();
  const opticap::core::Camera& camera = rig.cameras[0];
  synthetic::SeededRandom noise = synthetic::SeededRandom(1).Fork(1000);
  Views out;
  out.image_size = camera.image_size;
  for (int k = 0; k < kViews; ++k) {
    const auto projected = synthetic::ProjectBoardCorners(camera, board, poses[k].world_from_board);
    calib::BoardView view;
    out.object_points.emplace_back();
    out.image_points.emplace_back();
    for (std::size_t i = 0; i < projected.size(); ++i) {
      if (!projected[i].visible) continue;
      const Eigen::Vector2d pixel = projected[i].uv_px + 0.1 * Eigen::Vector2d(noise.Normal(), noise.Normal());
      view.corner_index.push_back(static_cast<int>(i));
      view.p_in_board.push_back(corners[i].p_in_board);
      view.position_px.push_back(pixel);
      out.object_points.back().emplace_back(corners[i].p_in_board.x(), corners[i].p_in_board.y(), 0.0f);
      out.image_points.back().emplace_back(pixel.x(), pixel.y());
    }
    out.views.push_back(std::move(view));
  }
  return out;
}

const Views& TheViews() {
  static const Views views = MakeViews();
  return views;
}

void BM_CalibrateIntrinsics(benchmark::State& state) {
  const Views& v = TheViews();
  for (auto _ : state) {
    auto report = calib::CalibrateIntrinsics(v.image_size, v.views);
    benchmark::DoNotOptimize(report.intrinsics.fx_px);
  }
}

void BM_OpenCvCalibrateCamera(benchmark::State& state) {
  const Views& v = TheViews();
  for (auto _ : state) {
    cv::Mat k, d;
    std::vector<cv::Mat> rvecs, tvecs;
    const double rms = cv::calibrateCamera(v.object_points, v.image_points,
                                           cv::Size(v.image_size.width_px, v.image_size.height_px), k, d, rvecs, tvecs);
    benchmark::DoNotOptimize(rms);
  }
}

BENCHMARK(BM_CalibrateIntrinsics)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OpenCvCalibrateCamera)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  TheViews();  // built before timing
  opticap::bench::BaselineRatioReporter reporter;
  reporter.AddRatio("BM_CalibrateIntrinsics", "BM_OpenCvCalibrateCamera", "at most 1 (no slower than OpenCV)");
  return opticap::bench::RunWithRatios(argc, argv, reporter);
}
