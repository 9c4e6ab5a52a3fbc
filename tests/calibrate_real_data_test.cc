// `opticap calibrate` on real photographs (../shared/data/calib, see each
// folder's PROVENANCE.md), laid out as calibration sessions in a temporary
// folder of links: OpenCV's stereo chessboard pair (cameras left and right,
// extrinsics from the boards both saw) against OpenCV 4.6's and mrcal 2.2's
// results on those images, and Pose2Sim's four cameras with
// --intrinsics-only against OpenCV's. docs/ACCURACY.md ("Rig calibration").

#include <cmath>
#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "opticap/core/rig.h"
#include "opticap/io/rig_file.h"
#include "run_command.h"
#include "shared_data.h"

namespace opticap::tests {
namespace {

namespace fs = std::filesystem;

void WriteChessboard(const fs::path& path, int rows, int cols, double square_m) {
  std::ofstream(path) << "kind = \"chessboard\"\nrows = " << rows << "\ncols = " << cols
                      << "\ntag_size_m = " << square_m << "\n[metadata]\nformat = \"opticap-board\"\nversion = 1\n";
}

nlohmann::json ReadJson(const fs::path& path) { return nlohmann::json::parse(std::ifstream(path)); }

class CalibrateRealData : public ::testing::Test {
 protected:
  void SetUp() override { folder_ = MakeTempFolder("opticap-calibrate-real"); }
  void TearDown() override { fs::remove_all(folder_); }
  fs::path folder_;
};

TEST_F(CalibrateRealData, OpenCvStereoPairAgreesWithOpenCvAndMrcal) {
  OPTICAP_SKIP_WITHOUT_SHARED_DATA("calib/opencv-stereo-9x6");
  const fs::path data = SharedDataDir() / "calib/opencv-stereo-9x6";
  const fs::path session = folder_ / "stereo";
  for (const char* camera : {"left", "right"}) {
    fs::create_directories(session / "board/images" / camera);
    for (const fs::directory_entry& entry : fs::directory_iterator(data)) {
      const std::string name = entry.path().filename().string();
      if (name.starts_with(camera) && entry.path().extension() == ".jpg") {
        fs::create_symlink(entry.path(), session / "board/images" / camera / name);
      }
    }
  }
  WriteChessboard(session / "board.toml", 7, 10, 0.025);  // 9 x 6 inner corners
  const fs::path rig_path = folder_ / "stereo.toml";
  const CommandResult result = RunOpticap({"calibrate", "--from", session.string(), "--out", rig_path.string()});
  ASSERT_EQ(result.exit_status, 0) << result.err;
  std::printf("%s", result.out.c_str());
  const core::Rig rig = io::ReadRigFile(rig_path);
  ASSERT_EQ(rig.cameras.size(), 2u);
  ASSERT_EQ(rig.cameras[0].name, "left");

  const nlohmann::json reference = ReadJson(data / "reference_opencv46.json");
  const auto print = [](const char* what, const core::Intrinsics& k, double fx, double cx, double cy) {
    std::printf("%s: fx %.2f vs %.2f, cx %.2f vs %.2f, cy %.2f vs %.2f\n", what, k.fx_px, fx, k.cx_px, cx, k.cy_px,
                cy);
  };
  // Left: within 3 px (focal) and 2 px (principal point) of OpenCV's
  // calibrateCamera on all 13 views.
  const nlohmann::json& left = reference.at("left_default");
  const core::Intrinsics& k_left = rig.cameras[0].intrinsics;
  print("left vs OpenCV", k_left, left.at("fx"), left.at("cx"), left.at("cy"));
  EXPECT_NEAR(k_left.fx_px, left.at("fx").get<double>(), 3.0);
  EXPECT_NEAR(k_left.cx_px, left.at("cx").get<double>(), 2.0);
  EXPECT_NEAR(k_left.cy_px, left.at("cy").get<double>(), 2.0);
  // Right: OpenCV's calibrateCamera is pulled by view 02's misplaced
  // corners (1.2 px per-view error there), which opticap rejects; it is
  // printed, and the bounds are asserted against mrcal's stereo solution on
  // the same images.
  const nlohmann::json& right = reference.at("right_default");
  const core::Intrinsics& k_right = rig.cameras[1].intrinsics;
  print("right vs OpenCV", k_right, right.at("fx"), right.at("cx"), right.at("cy"));
  const std::vector<double> mrcal =
      reference.at("mrcal_2_2_same_detections").at("stereo_OPENCV5_nowarp_no-outlier-rejection").at("cam1");
  print("right vs mrcal", k_right, mrcal[0], mrcal[2], mrcal[3]);
  EXPECT_NEAR(k_right.fx_px, mrcal[0], 3.0);
  EXPECT_NEAR(k_right.cx_px, mrcal[2], 2.0);
  EXPECT_NEAR(k_right.cy_px, mrcal[3], 2.0);

  // The baseline: within 1 mm of OpenCV's stereoCalibrate.
  const double baseline_m = (rig.cameras[1].CentreInWorld() - rig.cameras[0].CentreInWorld()).norm();
  const double opencv_m = reference.at("stereo_fix_intrinsic_from_default_mono").at("baseline_m");
  std::printf("baseline %.3f mm vs OpenCV %.3f mm\n", 1e3 * baseline_m, 1e3 * opencv_m);
  EXPECT_NEAR(baseline_m, opencv_m, 1e-3);
}

TEST_F(CalibrateRealData, Pose2SimIntrinsicsOnlyAgreeWithOpenCv) {
  OPTICAP_SKIP_WITHOUT_SHARED_DATA("calib/pose2sim-demo-chess-4x7");
  const fs::path data = SharedDataDir() / "calib/pose2sim-demo-chess-4x7";
  const fs::path session = folder_ / "pose2sim";
  fs::create_directories(session / "board");
  fs::create_directory_symlink(data, session / "board/images");  // its cam01..cam04 folders
  WriteChessboard(session / "board.toml", 8, 5, 0.06);             // 4 x 7 inner corners
  const fs::path rig_path = folder_ / "pose2sim.toml";
  const fs::path report_path = folder_ / "pose2sim.json";
  const CommandResult result = RunOpticap({"calibrate", "--from", session.string(), "--out", rig_path.string(),
                                           "--report", report_path.string(), "--intrinsics-only", "--min-views", "6"});
  ASSERT_EQ(result.exit_status, 0) << result.err;
  // Their corners cover under 60 % of the image: each camera is warned.
  EXPECT_NE(result.err.find("cam01: the corners reach"), std::string::npos) << result.err;
  const nlohmann::json reference = ReadJson(data / "reference_opencv46.json");
  const nlohmann::json report = ReadJson(report_path);
  ASSERT_EQ(report.at("cameras").size(), 4u);
  for (const nlohmann::json& camera : report.at("cameras")) {
    const std::string name = camera.at("name");
    SCOPED_TRACE(name);
    const nlohmann::json& opencv = reference.at("cameras").at(name).at("default5");
    const nlohmann::json& ours = camera.at("intrinsics");
    for (const char* parameter : {"fx", "fy", "cx", "cy"}) {
      const double value = ours.at(std::string(parameter) + "_px");
      const double sigma = ours.at("parameters").at(parameter).at("sigma");
      const double difference_sigmas = (value - opencv.at(parameter).get<double>()) / sigma;
      std::printf("%s %s: %.3f vs OpenCV %.3f (%.3f sigma)\n", name.c_str(), parameter, value,
                  opencv.at(parameter).get<double>(), difference_sigmas);
      EXPECT_LE(std::abs(difference_sigmas), 3.0);
    }
  }
}

}  // namespace
}  // namespace opticap::tests
