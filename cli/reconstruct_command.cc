// `opticap reconstruct --rig RIG --obs OBS --out TAKE.c3d [--markerset NAME|FILE]
// [--fill-gaps N] [--keep-unlabelled] [--report FILE.json]`: 2D observations
// to labelled 3D trajectories (triangulate/take_reconstruction.h), written as
// C3D with each sample's residual and camera mask.

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command_line.h"
#include "commands.h"
#include "gap_fill_report.h"
#include "opticap/core/error.h"
#include "opticap/io/atomic_file.h"
#include "opticap/io/body_template_file.h"
#include "opticap/io/c3d_trajectories.h"
#include "opticap/io/c3d_writer.h"
#include "opticap/io/observation_frames.h"
#include "opticap/io/observation_recording.h"
#include "opticap/io/rig_file.h"
#include "opticap/triangulate/take_reconstruction.h"

namespace opticap::cli {
namespace {

namespace fs = std::filesystem;

constexpr const char* kReconstructHelp =
    "usage: opticap reconstruct --rig RIG.toml --obs OBS.ocob --out TAKE.c3d\n"
    "                           [--markerset NAME|FILE] [--fill-gaps N] [--keep-unlabelled]\n"
    "                           [--report FILE.json]\n"
    "\n"
    "Reconstructs the 3D trajectories of the markers an observation recording saw\n"
    "(`opticap detect`), with the calibrated rig: correspondence and triangulation\n"
    "of the unlabelled centroids, tracking, labelling against a marker set and gap\n"
    "filling (docs/triangulation.md). Writes a C3D file in mm whose fourth words\n"
    "hold each sample's residual and contributing cameras; filled samples are\n"
    "flagged with residual 0 (docs/formats.md).\n"
    "\n"
    "  --rig RIG.toml          the calibrated rig (its cameras matched to the\n"
    "                          recording's by name)\n"
    "  --obs OBS.ocob          the observation recording\n"
    "  --out TAKE.c3d          the take to write\n"
    "  --markerset NAME|FILE   label with a marker set: a built-in (cmu41, hdm05,\n"
    "                          generic) or a template file (docs/formats.md); without\n"
    "                          it the trajectories stay unlabelled (*0, *1, ...)\n"
    "  --fill-gaps N           fill gaps of up to N frames (default 10, 0: none)\n"
    "  --keep-unlabelled       with --markerset, also write what no label fits\n"
    "  --report FILE.json      the summary and every count as JSON\n";

// Recording camera → rig camera, and what the caller should hear about it.
struct CameraMatch {
  std::vector<int> rig_of_recording;  // per recording camera
  std::vector<std::string> warnings;
};

// Matches the recording's cameras to the rig's by name (all names must be
// the rig's; rig cameras without observations are dropped throughout, with
// a warning); when the names differ but the counts agree, by order, with a
// warning. Image sizes must agree.
CameraMatch MatchCameras(const core::Rig& rig, const fs::path& rig_path,
                         const io::ObservationRecordingHeader& header, const fs::path& obs_path) {
  CameraMatch match;
  const int rig_count = static_cast<int>(rig.cameras.size());
  const int recording_count = static_cast<int>(header.cameras.size());
  const io::ObservationRecordingCamera* unknown = nullptr;  // the first recording camera the rig does not name
  for (const io::ObservationRecordingCamera& camera : header.cameras) {
    if (unknown == nullptr && rig.Find(camera.name) == nullptr) unknown = &camera;
  }
  if (unknown == nullptr) {
    for (const io::ObservationRecordingCamera& camera : header.cameras) {
      match.rig_of_recording.push_back(rig.Find(camera.name)->id.value());
    }
    std::vector<bool> seen(static_cast<std::size_t>(rig_count), false);
    for (int rig_index : match.rig_of_recording) seen[static_cast<std::size_t>(rig_index)] = true;
    for (int i = 0; i < rig_count; ++i) {
      if (!seen[static_cast<std::size_t>(i)]) {
        match.warnings.push_back("rig camera " + rig.cameras[static_cast<std::size_t>(i)].name +
                                 " has no observations in " + obs_path.string() + "; it counts as dropped throughout");
      }
    }
  } else if (recording_count == rig_count) {
    for (int i = 0; i < recording_count; ++i) match.rig_of_recording.push_back(i);
    match.warnings.push_back("the camera names of " + obs_path.string() + " are not those of " + rig_path.string() +
                             "; cameras matched by order");
  } else {
    throw core::FileError(obs_path, "has " + std::to_string(recording_count) + " cameras, the rig " +
                                        rig_path.string() + " has " + std::to_string(rig_count) + ", and camera " +
                                        unknown->name + " of the recording is not in the rig");
  }
  for (int i = 0; i < recording_count; ++i) {
    const io::ObservationRecordingCamera& recorded = header.cameras[static_cast<std::size_t>(i)];
    const int rig_index = match.rig_of_recording[static_cast<std::size_t>(i)];
    const core::Camera& camera = rig.cameras[static_cast<std::size_t>(rig_index)];
    if (recorded.image_size != camera.image_size) {
      throw core::FileError(obs_path, "camera " + recorded.name + " records " +
                                          std::to_string(recorded.image_size.width_px) + " x " +
                                          std::to_string(recorded.image_size.height_px) + " images, the rig's " +
                                          camera.name + " is " + std::to_string(camera.image_size.width_px) + " x " +
                                          std::to_string(camera.image_size.height_px) + " (" + rig_path.string() + ")");
    }
  }
  return match;
}

double Percent(std::int64_t part, std::int64_t whole) {
  return whole > 0 ? 100.0 * static_cast<double>(part) / static_cast<double>(whole) : 0.0;
}

nlohmann::ordered_json LabellingReportJson(const triangulate::LabellingReport& report) {
  return {{"tracks_labelled", report.tracks_labelled},
          {"tracks_unlabelled", report.tracks_unlabelled},
          {"duplicate_tracks", report.duplicate_tracks},
          {"samples_labelled", report.samples_labelled},
          {"samples_unlabelled", report.samples_unlabelled},
          {"markers_never_found", report.markers_never_found},
          {"splits", report.splits},
          {"swaps_detected", report.swaps_detected},
          {"identification_windows", report.identification_windows},
          {"scale", report.scale}};
}

// `missing_records`: (camera, frame) pairs the recording has no record
// for, which the reconstruction took as dropped.
nlohmann::ordered_json ReportJson(const triangulate::TakeReconstructionReport& report, std::int64_t missing_records,
                                  double seconds) {
  nlohmann::ordered_json out;
  out["frames"] = report.frames;
  out["cameras"] = report.camera_count;
  out["missing_camera_records"] = missing_records;
  out["markers"] = report.markers;
  out["labelled_markers"] = report.labelled_markers;
  out["measured_samples"] = report.measured_samples;
  out["filled_samples"] = report.filled_samples;
  out["missing_samples"] = report.missing_samples;
  out["reconstructed_percent"] =
      Percent(report.measured_samples, report.measured_samples + report.filled_samples + report.missing_samples);
  out["mean_residual_mm"] = report.mean_residual_m * 1000.0;
  const triangulate::FrameReconstructionStats& frame = report.frame_stats;
  out["frame_reconstruction"] = {{"dropped_camera_frames", frame.dropped_cameras},
                                 {"non_finite_centroids", frame.non_finite_centroids},
                                 {"outside_image_centroids", frame.outside_image_centroids},
                                 {"unused_centroids", frame.unused_centroids},
                                 {"predicted_points", frame.predicted_points},
                                 {"new_points", frame.new_points}};
  const triangulate::TrackerReport& tracking = report.tracking;
  out["tracking"] = {{"points", tracking.points},
                     {"continued_by_prediction", tracking.continued_by_prediction},
                     {"continued_by_gate", tracking.continued_by_gate},
                     {"jump_splits", tracking.jump_splits},
                     {"tracks_started", tracking.tracks_started},
                     {"tracks_dropped", tracking.tracks_dropped},
                     {"tracks_kept", tracking.tracks_kept}};
  out["labelling"] = LabellingReportJson(report.labelling);
  out["gap_filling"] = GapFillReportJson(report.gap_filling);
  out["warnings"] = report.warnings;
  out["time_s"] = seconds;
  return out;
}

}  // namespace

int RunReconstruct(const std::vector<std::string>& args) {
  const CommandLine command_line("reconstruct", args,
                                 {"--rig", "--obs", "--out", "--markerset", "--fill-gaps", "--report"},
                                 {"--keep-unlabelled", "--help"});
  if (command_line.Has("--help")) {
    std::cout << kReconstructHelp;
    return 0;
  }
  command_line.ExpectPositional(0, "no positional arguments (use --rig, --obs and --out)");
  const auto rig_path = command_line.Value("--rig");
  const auto obs_path = command_line.Value("--obs");
  const auto out_path = command_line.Value("--out");
  if (!rig_path || !obs_path || !out_path) {
    throw UsageError("reconstruct: --rig RIG.toml, --obs OBS.ocob and --out TAKE.c3d are required");
  }
  triangulate::TakeReconstructionOptions options;
  if (const auto fill = command_line.Integer("--fill-gaps")) {
    if (*fill < 0 || *fill > 100000) throw UsageError("reconstruct: --fill-gaps must be in 0..100000");
    options.gap_filling.max_gap_frames = static_cast<int>(*fill);
  }
  options.keep_unlabelled = command_line.Has("--keep-unlabelled");

  // Load everything before the long part, so a bad argument fails at once.
  const core::Rig rig = io::ReadRigFile(*rig_path);
  std::optional<triangulate::LabellingTemplate> labelling_template;
  std::string markerset_name;
  if (const auto markerset = command_line.Value("--markerset")) {
    const core::BodyTemplate body = io::LoadBodyTemplate(*markerset);
    labelling_template = triangulate::MakeLabellingTemplate(body.skeleton, body.marker_set);
    markerset_name = body.name;
  }
  io::ObservationRecordingReader reader{fs::path(*obs_path)};
  const CameraMatch match = MatchCameras(rig, *rig_path, reader.Header(), *obs_path);
  for (const std::string& warning : match.warnings) std::cerr << "warning: " << warning << "\n";

  const auto start = std::chrono::steady_clock::now();
  triangulate::TakeReconstructor reconstructor(rig, options);
  io::ObservationFrameReader frame_reader(reader);
  std::vector<core::CameraFrame> recorded;
  std::vector<core::CameraFrame> frames(rig.cameras.size());
  const bool progress = ::isatty(STDERR_FILENO) != 0;
  while (frame_reader.Next(recorded)) {
    for (std::size_t i = 0; i < frames.size(); ++i) {
      frames[i] = core::CameraFrame{core::CameraId(static_cast<int>(i)), frame_reader.Frame(), -1, true, {}};
    }
    for (std::size_t i = 0; i < recorded.size(); ++i) {
      core::CameraFrame& frame = frames[static_cast<std::size_t>(match.rig_of_recording[i])];
      frame = std::move(recorded[i]);
      frame.camera = core::CameraId(match.rig_of_recording[i]);
    }
    reconstructor.AddFrame(frames);
    if (progress && frame_reader.Frame() % 120 == 0) {
      std::fprintf(stderr, "\rreconstruct: frame %lld", static_cast<long long>(frame_reader.Frame()));
    }
  }
  if (progress) std::fprintf(stderr, "\n");
  if (frame_reader.Stats().frames == 0) throw core::FileError(*obs_path, "holds no frames");

  triangulate::TakeReconstruction result =
      reconstructor.Finish(labelling_template ? &*labelling_template : nullptr);
  const io::C3dFile c3d = io::C3dFromTrajectories(result.take, "mm");
  io::WriteC3d(c3d, *out_path);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const triangulate::TakeReconstructionReport& report = result.report;
  if (frame_reader.Stats().missing_records > 0) {
    // Part of the dropped camera frames the report already warns of.
    result.report.warnings.push_back(std::to_string(frame_reader.Stats().missing_records) +
                                     " of the dropped camera frames have no record in " + *obs_path);
  }
  for (const std::string& warning : report.warnings) std::cerr << "warning: " << warning << "\n";

  const std::int64_t samples = report.measured_samples + report.filled_samples + report.missing_samples;
  std::printf("rig:            %s (%d cameras)\n", rig_path->c_str(), report.camera_count);
  std::printf("observations:   %s (%zu cameras)\n", obs_path->c_str(), reader.Header().cameras.size());
  std::printf("frames:         %lld\n", static_cast<long long>(report.frames));
  if (labelling_template) {
    std::printf("markers:        %d of %d labelled (%s)%s\n", report.labelled_markers,
                labelling_template->MarkerCount(), markerset_name.c_str(),
                options.keep_unlabelled ? ", unlabelled kept" : "");
  } else {
    std::printf("markers:        %d unlabelled trajectories\n", report.markers);
  }
  std::printf("reconstructed:  %.2f %% of samples (%lld measured, %lld filled, %lld missing)\n",
              Percent(report.measured_samples, samples), static_cast<long long>(report.measured_samples),
              static_cast<long long>(report.filled_samples), static_cast<long long>(report.missing_samples));
  std::printf("mean residual:  %.3f mm\n", report.mean_residual_m * 1000.0);
  PrintGapFillSummary(report.gap_filling, options.gap_filling.max_gap_frames);
  std::printf("time:           %.2f s (%.0f frames/s)\n", seconds,
              seconds > 0.0 ? static_cast<double>(report.frames) / seconds : 0.0);
  std::printf("written to:     %s\n", out_path->c_str());
  if (const auto report_path = command_line.Value("--report")) {
    const nlohmann::ordered_json json = ReportJson(report, frame_reader.Stats().missing_records, seconds);
    io::WriteFileAtomically(*report_path, [&](std::ostream& stream) { stream << json.dump(2) << "\n"; });
    std::printf("report:         %s\n", report_path->c_str());
  }
  return 0;
}

}  // namespace opticap::cli
