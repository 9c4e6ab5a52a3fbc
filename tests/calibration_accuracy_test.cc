// `opticap calibrate` against the synthetic truth: the default calibration
// session (8 cameras, 1280 x 1024; board views, a 3-marker wand wave, an
// L-frame), rendered with `opticap synth --scene calibration`, calibrated
// from its frames alone, compared with the true rig; then the walk of the
// same seed (the same rig) reconstructed with the calibrated rig and with
// the true one. The goals are in docs/ACCURACY.md ("Rig calibration").
//
// OPTICAP_CALIBRATION_SEEDS (e.g. "1,3,4") runs other seeds; the suite runs
// seed 2.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "opticap/core/rig.h"
#include "opticap/io/rig_file.h"
#include "run_command.h"
#include "take_score.h"

namespace opticap::tests {
namespace {

namespace fs = std::filesystem;

constexpr double kRadToDeg = 180.0 / M_PI;

std::vector<int> Seeds() {
  std::vector<int> seeds;
  if (const char* text = std::getenv("OPTICAP_CALIBRATION_SEEDS")) {
    std::stringstream stream(text);
    std::string item;
    while (std::getline(stream, item, ',')) seeds.push_back(std::stoi(item));
  }
  if (seeds.empty()) seeds = {2};
  return seeds;
}

// The rigid transform b_from_a that best maps `a` onto `b` (Kabsch).
core::Rigid3 FitRigid(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  Eigen::Vector3d mean_a = Eigen::Vector3d::Zero(), mean_b = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) {
    mean_a += a[i];
    mean_b += b[i];
  }
  mean_a /= static_cast<double>(a.size());
  mean_b /= static_cast<double>(b.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) covariance += (b[i] - mean_b) * (a[i] - mean_a).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Eigen::Matrix3d rotation = svd.matrixU() * d * svd.matrixV().transpose();
  core::Rigid3 b_from_a;
  b_from_a.rotation = Eigen::Quaterniond(rotation);
  b_from_a.translation = mean_b - rotation * mean_a;
  return b_from_a;
}

struct RigErrors {
  double centre_rms_mm = 0.0, centre_max_mm = 0.0, orientation_max_deg = 0.0;
};

// Errors of `rig` against `truth`, after mapping `rig`'s world by
// truth_from_rig (the identity: as calibrated; a fit: the rig's own shape).
RigErrors CompareRigs(const core::Rig& rig, const core::Rig& truth, const core::Rigid3& truth_from_rig) {
  RigErrors errors;
  for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
    const core::Camera& camera = rig.cameras[c];
    const core::Camera& true_camera = truth.cameras[c];
    const double centre_mm = 1e3 * (truth_from_rig * camera.CentreInWorld() - true_camera.CentreInWorld()).norm();
    errors.centre_rms_mm += centre_mm * centre_mm;
    errors.centre_max_mm = std::max(errors.centre_max_mm, centre_mm);
    const Eigen::Quaterniond world_from_cam = truth_from_rig.rotation * camera.cam_from_world.rotation.conjugate();
    const Eigen::Quaterniond true_world_from_cam = true_camera.cam_from_world.rotation.conjugate();
    errors.orientation_max_deg =
        std::max(errors.orientation_max_deg, kRadToDeg * world_from_cam.angularDistance(true_world_from_cam));
  }
  errors.centre_rms_mm = std::sqrt(errors.centre_rms_mm / static_cast<double>(rig.cameras.size()));
  return errors;
}

// The largest distance, over a 16 px grid of the image, between where the
// true camera and the calibrated one put the same ray: what the calibrated
// focal length, principal point and distortion together move a pixel by.
double MaxPixelShift(const core::Camera& camera, const core::Camera& true_camera) {
  double largest = 0.0;
  for (int y = 0; y < true_camera.image_size.height_px; y += 16) {
    for (int x = 0; x < true_camera.image_size.width_px; x += 16) {
      const Eigen::Vector2d pixel(x, y);
      const Eigen::Vector3d ray = true_camera.RayInCamera(pixel);
      largest = std::max(largest, (camera.PixelFromCamera(ray) - pixel).norm());
    }
  }
  return largest;
}

class CalibrationAccuracy : public ::testing::Test {
 protected:
  void SetUp() override { folder_ = MakeTempFolder("opticap-calibration-accuracy"); }
  void TearDown() override { fs::remove_all(folder_); }
  fs::path folder_;
};

TEST_F(CalibrationAccuracy, DefaultSessionMeetsTheGoals) {
  double z_sum_squared = 0.0;
  int z_count = 0;
  for (const int seed : Seeds()) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const fs::path session = folder_ / ("session" + std::to_string(seed));
    const CommandResult synth = RunOpticap({"synth", "--scene", "calibration", "--seed", std::to_string(seed),
                                            "--recording", "--out", session.string()});
    ASSERT_EQ(synth.exit_status, 0) << synth.err;
    fs::rename(session / "rig.toml", folder_ / "true_rig.toml");  // what calibrate must not see
    const fs::path rig_path = folder_ / ("rig" + std::to_string(seed) + ".toml");
    const fs::path report_path = folder_ / ("report" + std::to_string(seed) + ".json");
    std::vector<std::string> calibrate_args = {"calibrate", "--from", session.string(), "--out", rig_path.string(),
                                               "--report", report_path.string()};
    const CommandResult calibrated = RunOpticap(calibrate_args);
    ASSERT_EQ(calibrated.exit_status, 0) << calibrated.err;
    std::printf("%s", calibrated.out.c_str());
    const core::Rig truth = io::ReadRigFile(folder_ / "true_rig.toml");
    const core::Rig rig = io::ReadRigFile(rig_path);
    ASSERT_EQ(rig.cameras.size(), truth.cameras.size());

    // Intrinsics.
    double focal_max = 0.0, principal_max_px = 0.0, shift_max_px = 0.0;
    for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
      const core::Intrinsics& k = rig.cameras[c].intrinsics;
      const core::Intrinsics& t = truth.cameras[c].intrinsics;
      ASSERT_EQ(rig.cameras[c].name, truth.cameras[c].name);
      focal_max = std::max({focal_max, std::abs(k.fx_px / t.fx_px - 1.0), std::abs(k.fy_px / t.fy_px - 1.0)});
      principal_max_px = std::max({principal_max_px, std::abs(k.cx_px - t.cx_px), std::abs(k.cy_px - t.cy_px)});
      shift_max_px = std::max(shift_max_px, MaxPixelShift(rig.cameras[c], truth.cameras[c]));
    }
    std::printf("seed %d intrinsics: focal max %.4f %%, principal point max %.3f px, pixel shift max %.3f px\n",
                seed, 100.0 * focal_max, principal_max_px, shift_max_px);
    EXPECT_LE(focal_max, 0.0005);
    EXPECT_LE(principal_max_px, 0.3);
    EXPECT_LE(shift_max_px, 0.5);

    // Extrinsics: as calibrated (the world from the L-frame), and the rig's
    // own shape (after the rigid transform that best fits the centres).
    std::vector<Eigen::Vector3d> centres, true_centres;
    for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
      centres.push_back(rig.cameras[c].CentreInWorld());
      true_centres.push_back(truth.cameras[c].CentreInWorld());
    }
    const RigErrors world = CompareRigs(rig, truth, core::Rigid3::Identity());
    const core::Rigid3 truth_from_rig = FitRigid(centres, true_centres);
    const RigErrors shape = CompareRigs(rig, truth, truth_from_rig);
    const double floor_tilt_deg =
        kRadToDeg * std::acos(std::clamp((truth_from_rig.rotation * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0));
    std::printf("seed %d world frame: centre RMS %.3f mm, max %.3f mm, orientation max %.4f deg\n", seed,
                world.centre_rms_mm, world.centre_max_mm, world.orientation_max_deg);
    std::printf("seed %d rig shape:   centre RMS %.3f mm, max %.3f mm, orientation max %.4f deg; floor off by "
                "%.4f deg and %.3f mm\n",
                seed, shape.centre_rms_mm, shape.centre_max_mm, shape.orientation_max_deg, floor_tilt_deg,
                1e3 * truth_from_rig.translation.norm());
    EXPECT_LE(shape.centre_rms_mm, 0.5);
    EXPECT_LE(shape.centre_max_mm, 1.0);
    EXPECT_LE(shape.orientation_max_deg, 0.01);

    // The wand's length, triangulated freely with the calibrated rig.
    const nlohmann::json report = nlohmann::json::parse(std::ifstream(report_path));
    const nlohmann::json& length = report.at("wand").at("length_error_mm");
    EXPECT_LE(std::abs(length.at("mean").get<double>()), 0.05);
    EXPECT_LE(length.at("sd").get<double>(), 0.3);

    // Honest uncertainty: each camera centre's error relative to the gauge
    // camera (whose pose the sigmas are relative to), in world axes, over
    // its predicted 1 sigma.
    const std::string gauge = report.at("wand").at("gauge_camera");
    const auto gauge_index = static_cast<std::size_t>(
        std::find_if(rig.cameras.begin(), rig.cameras.end(), [&](const core::Camera& c) { return c.name == gauge; }) -
        rig.cameras.begin());
    ASSERT_LT(gauge_index, rig.cameras.size());
    const core::Camera& gauge_camera = rig.cameras[gauge_index];
    const core::Camera& true_gauge = truth.cameras[gauge_index];
    const Eigen::Matrix3d world_from_gauge = gauge_camera.cam_from_world.RotationMatrix().transpose();
    for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
      if (c == gauge_index) continue;
      const Eigen::Vector3d in_gauge = gauge_camera.cam_from_world * rig.cameras[c].CentreInWorld();
      const Eigen::Vector3d true_in_gauge = true_gauge.cam_from_world * truth.cameras[c].CentreInWorld();
      const Eigen::Vector3d error_mm = 1e3 * world_from_gauge * (in_gauge - true_in_gauge);
      const Eigen::Vector3d& sigma_mm = rig.cameras[c].calibration->position_sigma_mm;
      for (int axis = 0; axis < 3; ++axis) {
        ASSERT_GT(sigma_mm[axis], 0.0);
        const double z = error_mm[axis] / sigma_mm[axis];
        z_sum_squared += z * z;
        ++z_count;
      }
    }

    // The walk of the same seed, same rig, reconstructed with the
    // calibrated rig and with the true one.
    const fs::path walk = folder_ / ("walk" + std::to_string(seed));
    const CommandResult walk_synth = RunOpticap(
        {"synth", "--scene", "walk", "--seed", std::to_string(seed), "--recording", "--out", walk.string()});
    ASSERT_EQ(walk_synth.exit_status, 0) << walk_synth.err;
    const CommandResult detected =
        RunOpticap({"detect", (walk / "frames.ocfr").string(), "--out", (walk / "obs.ocob").string()});
    ASSERT_EQ(detected.exit_status, 0) << detected.err;
    // The calibrated rig in the true world (moved by truth_from_rig): what
    // the calibration's own errors do to the reconstruction, apart from the
    // L-frame's definition of the world.
    core::Rig aligned = rig;
    for (core::Camera& camera : aligned.cameras) camera.cam_from_world = camera.cam_from_world * truth_from_rig.Inverse();
    const fs::path aligned_path = folder_ / ("aligned" + std::to_string(seed) + ".toml");
    io::WriteRigFile(aligned, aligned_path);
    for (const auto& [name, rig_file] : {std::pair<std::string, fs::path>{"calibrated rig", rig_path},
                                         std::pair<std::string, fs::path>{"calibrated rig in the true world", aligned_path},
                                         std::pair<std::string, fs::path>{"true rig", walk / "rig.toml"}}) {
      const fs::path take = walk / "take.c3d";
      const CommandResult reconstructed =
          RunOpticap({"reconstruct", "--rig", rig_file.string(), "--obs", (walk / "obs.ocob").string(), "--out",
                      take.string(), "--markerset", "cmu41"});
      ASSERT_EQ(reconstructed.exit_status, 0) << reconstructed.err;
      const TakeScore score = ScoreTake(walk, ReadTake(take));
      PrintScore("seed " + std::to_string(seed) + " walk, " + name, score);
      if (name != "true rig") {
        EXPECT_GE(score.ReconstructedPercent(), 99.5);
        EXPECT_EQ(score.swaps, 0);
        EXPECT_EQ(score.markers_found, score.truth_markers);
      }
      // In the L-frame's world the walk is also off by the world's turn
      // (docs/calibration.md, "Floor"); the calibration's own error is
      // what is left in the true world.
      if (name == "calibrated rig in the true world") {
        EXPECT_LE(score.rms_error_m, 0.3e-3);
      }
    }
  }
  const double z_rms = std::sqrt(z_sum_squared / std::max(1, z_count));
  std::printf("camera centre error / predicted sigma: RMS %.3f over %d axes\n", z_rms, z_count);
  EXPECT_GE(z_rms, 0.5);
  EXPECT_LE(z_rms, 2.0);
}

// The same session with a board lying on the floor (floorboard/): the world
// from its corners instead of the L-frame's markers. The default board's
// tags are too small on the floor from the default rig
// (docs/calibration.md, "Floor from a board"): the session uses a 5 x 7
// board of 180 mm tags for everything.
TEST_F(CalibrationAccuracy, FloorBoardSessionPutsTheRigInTheWorld) {
  const int seed = 2;
  const fs::path scene = folder_ / "floor_board.toml";
  std::ofstream(scene) << "[scene]\nbase = \"calibration\"\n[calibration]\nfloor_board = true\n"
                          "[calibration.board]\nrows = 5\ncols = 7\ntag_size_m = 0.18\n";
  const fs::path session = folder_ / "floor_session";
  const CommandResult synth = RunOpticap({"synth", "--scene", scene.string(), "--seed", std::to_string(seed),
                                          "--recording", "--out", session.string()});
  ASSERT_EQ(synth.exit_status, 0) << synth.err;
  fs::rename(session / "rig.toml", folder_ / "true_rig.toml");  // what calibrate must not see
  const fs::path rig_path = folder_ / "floor_rig.toml";
  const fs::path report_path = folder_ / "floor_report.json";
  const CommandResult calibrated = RunOpticap(
      {"calibrate", "--from", session.string(), "--out", rig_path.string(), "--report", report_path.string()});
  ASSERT_EQ(calibrated.exit_status, 0) << calibrated.err;
  const core::Rig truth = io::ReadRigFile(folder_ / "true_rig.toml");
  const core::Rig rig = io::ReadRigFile(rig_path);
  ASSERT_EQ(rig.cameras.size(), truth.cameras.size());
  for (std::size_t c = 0; c < rig.cameras.size(); ++c) ASSERT_EQ(rig.cameras[c].name, truth.cameras[c].name);

  const nlohmann::json report = nlohmann::json::parse(std::ifstream(report_path));
  ASSERT_TRUE(report.contains("floor_board"));
  EXPECT_FALSE(report.contains("floor"));  // the L-frame was not used, and a warning says so
  EXPECT_NE(report.at("warnings").dump().find("L-frame (lframe/) was not used"), std::string::npos);
  EXPECT_EQ(report.at("floor_board").at("cameras_used").get<int>(), static_cast<int>(truth.cameras.size()));

  const RigErrors world = CompareRigs(rig, truth, core::Rigid3::Identity());
  std::printf("seed %d floor board world frame: centre RMS %.3f mm, max %.3f mm, orientation max %.4f deg\n", seed,
              world.centre_rms_mm, world.centre_max_mm, world.orientation_max_deg);
  // The goals of the rig's own shape, now in the world frame
  // (docs/calibration.md, "Floor from a board").
  EXPECT_LE(world.centre_rms_mm, 0.5);
  EXPECT_LE(world.centre_max_mm, 1.0);
  EXPECT_LE(world.orientation_max_deg, 0.01);
}

}  // namespace
}  // namespace opticap::tests
