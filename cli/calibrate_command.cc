// `opticap calibrate --from DIR --out RIG.toml [--report FILE.json]
// [--intrinsics-only] [--intrinsics RIG.toml] [--threads N]`: calibrates a
// camera rig from a calibration session folder (calib/session_calibration.h).

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>

#include "command_line.h"
#include "commands.h"
#include "opticap/calib/session_calibration.h"
#include "opticap/calib/session_report.h"
#include "opticap/core/error.h"
#include "opticap/io/rig_file.h"

namespace opticap::cli {
namespace {

constexpr const char* kCalibrateHelp =
    "usage: opticap calibrate --from DIR --out RIG.toml [--report FILE.json]\n"
    "                         [--intrinsics-only] [--intrinsics RIG.toml] [--fixed-intrinsics]\n"
    "                         [--min-views N] [--threads N]\n"
    "\n"
    "Calibrates a camera rig from a calibration session folder, the layout\n"
    "`opticap synth --scene calibration` writes (docs/formats.md, \"Calibration\n"
    "session\"): board.toml with board/images/<camera>/* or board/frames.ocfr give\n"
    "each camera's intrinsics; wand/ with wand.toml the extrinsics and the metric\n"
    "scale (without a wand: the boards several cameras saw at once); floorboard/\n"
    "(the board lying on the floor) or else lframe/ with lframe.toml the floor and\n"
    "the origin. A rig.toml in DIR is never read.\n"
    "\n"
    "  --from DIR           the calibration session folder\n"
    "  --out RIG.toml       the rig to write (docs/formats.md, \"Rig file\")\n"
    "  --report FILE.json   also write the calibration's report, and beside it\n"
    "                       FILE_rig.png (the rig from above and from the side) and\n"
    "                       FILE_residuals.png (each camera's board residuals)\n"
    "  --intrinsics-only    calibrate each camera's intrinsics from its board images\n"
    "                       alone; the rig has no extrinsics\n"
    "  --intrinsics RIG.toml  take the intrinsics from a rig file instead of boards\n"
    "  --fixed-intrinsics   keep the boards' intrinsics as they are in the wand's bundle\n"
    "                       adjustment (by default it refines them, the boards' estimate\n"
    "                       as a prior)\n"
    "  --min-views N        board views a camera needs for its intrinsics (default 8)\n"
    "  --threads N          image reading and detection threads (default: all cores)\n";

const char* Sigma(double value, char* buffer, std::size_t size) {
  if (std::isfinite(value)) {
    std::snprintf(buffer, size, "%.3f", value);
  } else {
    std::snprintf(buffer, size, "-");
  }
  return buffer;
}

}  // namespace

int RunCalibrate(const std::vector<std::string>& args) {
  const CommandLine command_line("calibrate", args, {"--from", "--out", "--report", "--intrinsics", "--min-views", "--threads"},
                                 {"--intrinsics-only", "--fixed-intrinsics", "--help"});
  if (command_line.Has("--help")) {
    std::cout << kCalibrateHelp;
    return 0;
  }
  command_line.ExpectPositional(0, "no positional argument (the session folder goes with --from)");
  const auto from = command_line.Value("--from");
  if (!from) throw UsageError("calibrate: --from DIR is required");
  const auto out = command_line.Value("--out");
  if (!out) throw UsageError("calibrate: --out RIG.toml is required");

  calib::SessionCalibrationOptions options;
  options.from = *from;
  options.intrinsics_only = command_line.Has("--intrinsics-only");
  options.refine_intrinsics_with_wand = !command_line.Has("--fixed-intrinsics");
  if (const auto intrinsics = command_line.Value("--intrinsics")) {
    if (options.intrinsics_only) throw UsageError("calibrate: --intrinsics and --intrinsics-only exclude each other");
    options.intrinsics = io::ReadRigFile(*intrinsics);
  }
  if (const auto views = command_line.Integer("--min-views")) {
    if (*views < 3 || *views > 100000) throw UsageError("calibrate: --min-views must be in 3..100000");
    options.intrinsic.min_views = static_cast<int>(*views);
  }
  if (const auto threads = command_line.Integer("--threads")) {
    if (*threads < 1 || *threads > 1024) throw UsageError("calibrate: --threads must be in 1..1024");
    options.threads = static_cast<int>(*threads);
  }
  if (::isatty(STDERR_FILENO)) {
    options.progress = [last_stage = std::string(), last = -1](std::string_view stage, double fraction) mutable {
      const int percent = static_cast<int>(fraction * 100.0);
      if (stage == last_stage && percent == last) return;
      if (stage != last_stage && !last_stage.empty() && last < 100) std::fprintf(stderr, "\n");
      last_stage = stage;
      last = percent;
      std::fprintf(stderr, "\rcalibrate: %-10s %3d %%", last_stage.c_str(), percent);
      if (percent >= 100) std::fprintf(stderr, "\n");
    };
  }

  const auto start = std::chrono::steady_clock::now();
  const calib::SessionCalibrationReport report = calib::CalibrateSession(options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  io::WriteRigFile(report.rig, *out);
  if (const auto report_path = command_line.Value("--report")) calib::WriteSessionReport(report, *report_path);

  std::printf("%-10s %6s %8s %9s %9s %8s %9s %9s %9s\n", "camera", "views", "corners", "fx px", "rms px", "world mm",
              "pos σ mm", "rot σ deg", "coverage");
  for (std::size_t c = 0; c < report.rig.cameras.size(); ++c) {
    const core::Camera& camera = report.rig.cameras[c];
    const calib::SessionCameraReport& camera_report = report.cameras[c];
    const core::CameraCalibrationQuality quality = camera.calibration.value_or(core::CameraCalibrationQuality{});
    char position[32], orientation[32];
    std::printf("%-10s %6d %8d %9.2f %9.3f %8.3f %9s %9s %9.2f\n", camera.name.c_str(), camera_report.board_views,
                camera_report.board_corners, camera.intrinsics.fx_px, quality.image_rms_px, quality.world_rms_mm,
                Sigma(quality.position_sigma_mm.norm(), position, sizeof position),
                Sigma(quality.orientation_sigma_deg.norm(), orientation, sizeof orientation), quality.coverage);
  }
  if (report.wand) {
    const calib::WandLengthError& length = report.wand->length_error;
    std::printf("wand:      %d frames, image RMS %.3f px, length error mean %+.3f mm, SD %.3f mm, max %.3f mm\n",
                report.wand->wand_frames_used, report.wand->image_rms_px, length.mean_mm, length.sd_mm,
                length.max_abs_mm);
  }
  if (report.board_extrinsics) {
    std::printf("boards:    %d frames seen by several cameras, image RMS %.3f px\n",
                report.board_extrinsics->frames_used, report.board_extrinsics->image_rms_px);
  }
  if (report.floor) {
    std::printf("floor:     L-frame fitted to %.3f mm RMS over %d frames\n", report.floor->fit_rms_mm,
                report.floor->frames_used);
  }
  for (const std::string& warning : report.warnings) std::fprintf(stderr, "warning: %s\n", warning.c_str());
  std::printf("time:      %.1f s\n", seconds);
  std::printf("rig:       %s\n", out->c_str());
  return 0;
}

}  // namespace opticap::cli
