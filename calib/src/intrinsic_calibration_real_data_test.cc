// Intrinsic calibration from chessboard corners OpenCV 4.6 detected in real
// images (/work/shared/data/calib, see each folder's PROVENANCE.md), against
// OpenCV 4.6's own calibrateCamera results on the same corners, stored in the
// folder's reference_opencv46.json. Skipped when the data is missing.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "opticap/calib/intrinsic_calibration.h"

namespace opticap::calib {
namespace {

const std::filesystem::path kCalibData = std::filesystem::path(OPTICAP_SHARED_DATA_DIR) / "calib";

nlohmann::json ReadJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// Corner k of a chessboard with `columns` inner corners per row, in
// findChessboardCorners' order: at (k mod columns, k div columns) squares.
BoardView ChessboardView(const nlohmann::json& corners_px, int columns, double square_m, const std::string& source) {
  BoardView view;
  view.source = source;
  for (std::size_t k = 0; k < corners_px.size(); ++k) {
    view.corner_index.push_back(static_cast<int>(k));
    view.p_in_board.emplace_back(square_m * static_cast<double>(k % columns),
                                 square_m * static_cast<double>(k / columns), 0.0);
    view.position_px.emplace_back(corners_px[k][0].get<double>(), corners_px[k][1].get<double>());
  }
  return view;
}

void Print(const std::string& name, const IntrinsicCalibrationReport& report, const nlohmann::json& reference) {
  std::printf(
      "%s: fx %.3f fy %.3f cx %.3f cy %.3f (1 sigma %.3f %.3f %.3f %.3f) rms %.4f px, %d rejected, grid %.2f hull "
      "%.2f\n",
      name.c_str(), report.intrinsics.fx_px, report.intrinsics.fy_px, report.intrinsics.cx_px, report.intrinsics.cy_px,
      report.stddev[0], report.stddev[1], report.stddev[2], report.stddev[3], report.rms_px, report.corners_rejected,
      report.grid_coverage, report.hull_coverage);
  std::printf("%*s  OpenCV 4.6: fx %.3f fy %.3f cx %.3f cy %.3f (1 sigma %.3f %.3f %.3f %.3f) rms %.4f px\n",
              static_cast<int>(name.size()), "", reference["fx"].get<double>(), reference["fy"].get<double>(),
              reference["cx"].get<double>(), reference["cy"].get<double>(),
              reference["stddev_fx_fy_cx_cy"][0].get<double>(), reference["stddev_fx_fy_cx_cy"][1].get<double>(),
              reference["stddev_fx_fy_cx_cy"][2].get<double>(), reference["stddev_fx_fy_cx_cy"][3].get<double>(),
              reference["rms_px"].get<double>());
  for (const std::string& warning : report.warnings) std::printf("  warning: %s\n", warning.c_str());
}

TEST(IntrinsicCalibrationRealDataTest, OpenCvStereoSample) {
  const std::filesystem::path folder = kCalibData / "opencv-stereo-9x6";
  if (!std::filesystem::is_directory(folder)) GTEST_SKIP() << "real test data missing: " << folder << " does not exist";
  const nlohmann::json json = ReadJson(folder / "reference_opencv46.json");
  const int columns = json["board_inner_corners"][0].get<int>();
  const double square_m = json["square_m"].get<double>();
  const core::ImageSize image_size{json["image_size"][0].get<int>(), json["image_size"][1].get<int>()};
  for (const std::string side : {"left", "right"}) {
    std::vector<BoardView> views;
    for (const auto& name : json["detected_views"][side]) {
      const std::string view = name.get<std::string>();
      views.push_back(ChessboardView(json["corners_px"][side][view], columns, square_m, side + view + ".jpg"));
    }
    // OpenCV's result with its default flags: 5 coefficients, fx and fy free.
    const nlohmann::json& reference = json[side + "_default"];
    const double reference_k[4] = {reference["fx"].get<double>(), reference["fy"].get<double>(),
                                   reference["cx"].get<double>(), reference["cy"].get<double>()};
    const nlohmann::json& reference_sigma = reference["stddev_fx_fy_cx_cy"];

    // calibrateCamera's cost (plain least squares, every corner): its minimum.
    IntrinsicCalibrationOptions plain;
    plain.robust_loss = false;
    plain.max_outlier_rounds = 0;
    const IntrinsicCalibrationReport same = CalibrateIntrinsics(image_size, views, plain);
    Print(side + " (least squares, all corners)", same, reference);
    const double same_k[4] = {same.intrinsics.fx_px, same.intrinsics.fy_px, same.intrinsics.cx_px,
                              same.intrinsics.cy_px};
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(same_k[k], reference_k[k], k < 2 ? 3.0 : 2.0) << side << " " << k;
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(same_k[k], reference_k[k], 0.01) << side << " " << k;
    EXPECT_NEAR(same.rms_px, reference["rms_px"].get<double>(), 1e-4) << side;

    // The defaults: Huber loss and outlier rejection. View 02's corners are
    // off by 1.2 px RMS (PROVENANCE.md); rejecting the worst of them moves the
    // focal length by 2 px (left) and 4 px (right), by less than 3 of OpenCV's
    // own σ, and, on the left, to within a pixel of mrcal's result with its
    // outlier rejection on these corners.
    const IntrinsicCalibrationReport robust = CalibrateIntrinsics(image_size, views);
    Print(side + " (defaults)", robust, reference);
    const double robust_k[4] = {robust.intrinsics.fx_px, robust.intrinsics.fy_px, robust.intrinsics.cx_px,
                                robust.intrinsics.cy_px};
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(robust_k[k], reference_k[k], 3.0 * reference_sigma[k].get<double>()) << side << " " << k;
    }
    EXPECT_GT(robust.corners_rejected, 0) << side;
    EXPECT_LT(robust.corners_rejected, 30) << side;
    if (side == "left") {
      const nlohmann::json& mrcal =
          json["mrcal_2_2_same_detections"]["left_OPENCV5_nowarp_default-outlier-rejection"]["intrinsics"];
      for (int k = 0; k < 4; ++k) EXPECT_NEAR(robust_k[k], mrcal[k].get<double>(), 1.0) << "mrcal " << k;
    }
  }
}

TEST(IntrinsicCalibrationRealDataTest, Pose2SimDemoChessboard) {
  const std::filesystem::path folder = kCalibData / "pose2sim-demo-chess-4x7";
  if (!std::filesystem::is_directory(folder)) GTEST_SKIP() << "real test data missing: " << folder << " does not exist";
  const nlohmann::json json = ReadJson(folder / "reference_opencv46.json");
  const int columns = json["pattern_inner_corners"][0].get<int>();
  const double square_m = json["square_m"].get<double>();
  for (const auto& [name, camera] : json["cameras"].items()) {
    const core::ImageSize image_size{camera["image_size"][0].get<int>(), camera["image_size"][1].get<int>()};
    std::vector<BoardView> views;
    for (const auto& view : camera["views_used"]) {
      const std::string file = view.get<std::string>();
      views.push_back(ChessboardView(camera["corners_px"][file], columns, square_m, file));
    }
    IntrinsicCalibrationOptions options;
    options.min_views = 6;  // the demo has 6 or 7 views per camera
    const IntrinsicCalibrationReport report = CalibrateIntrinsics(image_size, views, options);
    const nlohmann::json& reference = camera["default5"];
    Print(name, report, reference);
    const char* const keys[] = {"fx", "fy", "cx", "cy"};
    const double estimate[4] = {report.intrinsics.fx_px, report.intrinsics.fy_px, report.intrinsics.cx_px,
                                report.intrinsics.cy_px};
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(estimate[k], reference[keys[k]].get<double>(), 3.0 * report.stddev[k]) << name << " " << keys[k];
    }
    // The corners cover under 60 % of the image: said in the report.
    EXPECT_FALSE(report.warnings.empty()) << name;
  }
}

}  // namespace
}  // namespace opticap::calib
