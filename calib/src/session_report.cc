#include "opticap/calib/session_report.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "opticap/io/atomic_file.h"

namespace opticap::calib {
namespace {

using nlohmann::json;

// NaN and infinities have no JSON form: null.
json Number(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

json Vector(const Eigen::Vector3d& v) { return json::array({Number(v.x()), Number(v.y()), Number(v.z())}); }

json IntrinsicsJson(const IntrinsicCalibrationReport& intrinsics) {
  json parameters = json::object();
  for (std::size_t p = 0; p < intrinsics.parameter_names.size(); ++p) {
    const Eigen::Index i = static_cast<Eigen::Index>(p);
    parameters[intrinsics.parameter_names[p]] = {
        {"sigma", i < intrinsics.stddev.size() ? Number(intrinsics.stddev[i]) : json(nullptr)}};
  }
  const core::Distortion& d = intrinsics.distortion;
  return {{"fx_px", intrinsics.intrinsics.fx_px},
          {"fy_px", intrinsics.intrinsics.fy_px},
          {"cx_px", intrinsics.intrinsics.cx_px},
          {"cy_px", intrinsics.intrinsics.cy_px},
          {"distortion", json::array({d.k1, d.k2, d.p1, d.p2, d.k3, d.k4, d.k5, d.k6})},
          {"parameters", parameters},
          {"rms_px", intrinsics.rms_px},
          {"residual_sigma_px", intrinsics.residual_sigma_px},
          {"views_used", intrinsics.views_used},
          {"corners_used", intrinsics.corners_used},
          {"corners_rejected", intrinsics.corners_rejected},
          {"grid_coverage", intrinsics.grid_coverage},
          {"hull_coverage", intrinsics.hull_coverage},
          {"converged", intrinsics.converged}};
}

}  // namespace

std::string FormatSessionReportJson(const SessionCalibrationReport& report) {
  json cameras = json::array();
  for (std::size_t c = 0; c < report.cameras.size(); ++c) {
    const SessionCameraReport& camera = report.cameras[c];
    json entry = {{"name", camera.name},
                  {"image_size", json::array({camera.image_size.width_px, camera.image_size.height_px})},
                  {"board_images", camera.board_images},
                  {"board_views", camera.board_views},
                  {"board_corners", camera.board_corners}};
    if (camera.intrinsics) {
      entry["intrinsics"] = IntrinsicsJson(*camera.intrinsics);
      // Per view: its image, whether it took part, its RMS and outliers.
      json views = json::array();
      for (std::size_t v = 0; v < camera.intrinsics->views.size(); ++v) {
        const IntrinsicViewResult& view = camera.intrinsics->views[v];
        views.push_back({{"source", v < camera.view_sources.size() ? camera.view_sources[v] : std::string()},
                         {"frame", v < camera.view_frames.size() ? camera.view_frames[v] : -1},
                         {"used", view.used},
                         {"rms_px", Number(view.rms_px)},
                         {"corners_used", view.corners_used},
                         {"outliers", view.outliers.size()}});
      }
      entry["views"] = views;
    }
    if (c < report.rig.cameras.size() && report.rig.cameras[c].calibration) {
      const core::CameraCalibrationQuality& quality = *report.rig.cameras[c].calibration;
      entry["image_rms_px"] = Number(quality.image_rms_px);
      entry["world_rms_mm"] = Number(quality.world_rms_mm);
      entry["observations"] = quality.observations;
      entry["position_sigma_mm"] = Vector(quality.position_sigma_mm);
      entry["orientation_sigma_deg"] = Vector(quality.orientation_sigma_deg);
      entry["centre_in_world_m"] = Vector(report.rig.cameras[c].CentreInWorld());
    }
    if (report.wand) {
      for (const WandCameraCalibration& wand_camera : report.wand->cameras) {
        if (wand_camera.name != camera.name) continue;
        entry["wand"] = {{"frames_found", wand_camera.wand_frames_found},
                         {"frames_used", wand_camera.wand_frames_used},
                         {"frames_rejected", wand_camera.wand_frames_rejected},
                         {"image_rms_px", Number(wand_camera.image_rms_px)},
                         {"world_rms_mm", Number(wand_camera.world_rms_mm)}};
      }
    }
    cameras.push_back(entry);
  }
  json out = {{"format", "opticap-calibration-report"}, {"version", 1}, {"cameras", cameras}};
  if (report.wand) {
    const WandCalibrationReport& wand = *report.wand;
    out["wand"] = {{"gauge_camera", wand.gauge_camera},
                   {"frames_used", wand.wand_frames_used},
                   {"camera_frames_rejected", wand.camera_frames_rejected},
                   {"image_rms_px", Number(wand.image_rms_px)},
                   {"residual_sigma_px", Number(wand.residual_sigma_px)},
                   {"world_rms_mm", Number(wand.world_rms_mm)},
                   {"length_error_mm",
                    {{"frames", wand.length_error.frames},
                     {"mean", Number(wand.length_error.mean_mm)},
                     {"sd", Number(wand.length_error.sd_mm)},
                     {"max_abs", Number(wand.length_error.max_abs_mm)}}},
                   {"iterations", wand.iterations},
                   {"covariance_computed", wand.covariance_computed}};
  }
  if (report.board_extrinsics) {
    const BoardExtrinsicsReport& boards = *report.board_extrinsics;
    out["board_extrinsics"] = {{"gauge_camera", boards.gauge_camera},
                               {"frames_used", boards.frames_used},
                               {"corners_used", boards.corners_used},
                               {"corners_rejected", boards.corners_rejected},
                               {"image_rms_px", Number(boards.image_rms_px)},
                               {"residual_sigma_px", Number(boards.residual_sigma_px)},
                               {"iterations", boards.iterations},
                               {"covariance_computed", boards.covariance_computed}};
  }
  if (report.floor) {
    json markers = json::array();
    for (std::size_t m = 0; m < report.floor->markers_in_rig.size(); ++m) {
      markers.push_back({{"in_rig_m", Vector(report.floor->markers_in_rig[m])},
                         {"frames", m < report.floor->marker_frames.size() ? report.floor->marker_frames[m] : 0}});
    }
    out["floor"] = {{"fit_rms_mm", Number(report.floor->fit_rms_mm)},
                    {"frames_used", report.floor->frames_used},
                    {"markers", markers}};
  }
  if (report.floor_board) {
    const FloorBoardCalibrationReport& board = *report.floor_board;
    json cameras_json = json::array();
    for (const FloorBoardCameraReport& camera : board.cameras) {
      cameras_json.push_back({{"name", camera.name},
                              {"corners_found", camera.corners_found},
                              {"corners_used", camera.corners_used},
                              {"image_rms_px", Number(camera.image_rms_px)}});
    }
    constexpr double kRadToDeg = 180.0 / M_PI;
    out["floor_board"] = {{"cameras_used", board.cameras_used},
                          {"corners_used", board.corners_used},
                          {"corners_rejected", board.corners_rejected},
                          {"image_rms_px", Number(board.image_rms_px)},
                          {"start_camera", board.start_camera},
                          {"tilt_sigma_deg", Number(kRadToDeg * board.tilt_sigma_rad)},
                          {"yaw_sigma_deg", Number(kRadToDeg * board.yaw_sigma_rad)},
                          {"origin_sigma_mm", Vector(1e3 * board.origin_sigma_m)},
                          {"cameras", cameras_json}};
  }
  out["warnings"] = report.warnings;
  return out.dump(2) + "\n";
}

std::filesystem::path RigPicturePath(const std::filesystem::path& path) {
  return path.parent_path() / (path.stem().string() + "_rig.png");
}

std::filesystem::path ResidualPicturePath(const std::filesystem::path& path) {
  return path.parent_path() / (path.stem().string() + "_residuals.png");
}

void WriteSessionReport(const SessionCalibrationReport& report, const std::filesystem::path& path) {
  const std::string text = FormatSessionReportJson(report);
  io::WriteFileAtomically(path, [&text](std::ostream& out) { out << text; });
  DrawRigPicture(report.rig, std::nullopt, RigPicturePath(path));
  if (!report.board_residuals.empty()) DrawResidualPicture(report.board_residuals, ResidualPicturePath(path));
}

}  // namespace opticap::calib
