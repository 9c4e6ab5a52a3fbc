// `opticap detect INPUT --out OBS.ocob [--threshold X] [--local-background]
// [--min-diameter PX] [--max-diameter PX] [--csv OUT.csv] [--threads N]`:
// finds the markers' blobs in every frame of a capture and writes their
// centroids as an observation recording (detect/detect_capture.h).

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>

#include "command_line.h"
#include "commands.h"
#include "opticap/core/error.h"
#include "opticap/detect/detect_capture.h"

namespace opticap::cli {
namespace {

constexpr const char* kDetectHelp =
    "usage: opticap detect INPUT --out OBS.ocob [--threshold X] [--local-background]\n"
    "                      [--min-diameter PX] [--max-diameter PX] [--csv OUT.csv] [--threads N]\n"
    "\n"
    "Finds the bright blobs (marker images) in every frame of a capture and writes\n"
    "their centroids, sizes and intensities as an observation recording (.ocob,\n"
    "docs/formats.md). INPUT is a capture folder as `opticap synth` writes it\n"
    "(images/camNN/FFFFFF.png, cameras from rig.toml when present; frames missing\n"
    "from a camera's folder are dropped) or a frame recording (.ocfr).\n"
    "\n"
    "  --out OBS.ocob       the observation recording to write\n"
    "  --threshold X        blob threshold, fraction of full scale (default 0.1);\n"
    "                       with --local-background, the height above the background\n"
    "  --local-background   threshold above a per-tile background estimate\n"
    "  --min-diameter PX    smallest blob kept, equivalent diameter (default 1.5)\n"
    "  --max-diameter PX    largest blob kept (default 50)\n"
    "  --csv OUT.csv        also write the centroids as CSV\n"
    "  --threads N          detection threads (default: all cores)\n";

}  // namespace

int RunDetect(const std::vector<std::string>& args) {
  const CommandLine command_line("detect", args,
                                 {"--out", "--threshold", "--min-diameter", "--max-diameter", "--csv", "--threads"},
                                 {"--local-background", "--help"});
  if (command_line.Has("--help")) {
    std::cout << kDetectHelp;
    return 0;
  }
  command_line.ExpectPositional(1, "one INPUT (a capture folder or a .ocfr frame recording)");
  const auto out = command_line.Value("--out");
  if (!out) throw UsageError("detect: --out OBS.ocob is required");

  detect::DetectCaptureOptions options;
  options.input = command_line.Positional()[0];
  options.output = *out;
  if (const auto csv = command_line.Value("--csv")) options.csv_path = *csv;
  if (command_line.Has("--local-background")) options.blobs.threshold_mode = detect::ThresholdMode::kLocalBackground;
  if (const auto threshold = command_line.Number("--threshold")) {
    if (*threshold <= 0.0 || *threshold >= 1.0) throw UsageError("detect: --threshold must be in (0, 1)");
    options.blobs.threshold = *threshold;
  }
  if (const auto min_diameter = command_line.Number("--min-diameter")) {
    if (*min_diameter < 0.0) throw UsageError("detect: --min-diameter must be >= 0");
    options.blobs.min_diameter_px = *min_diameter;
  }
  if (const auto max_diameter = command_line.Number("--max-diameter")) {
    if (*max_diameter <= 0.0) throw UsageError("detect: --max-diameter must be > 0");
    options.blobs.max_diameter_px = *max_diameter;
  }
  if (options.blobs.min_diameter_px > options.blobs.max_diameter_px) {
    throw UsageError("detect: --min-diameter is above --max-diameter");
  }
  if (const auto threads = command_line.Integer("--threads")) {
    if (*threads < 1 || *threads > 1024) throw UsageError("detect: --threads must be in 1..1024");
    options.threads = static_cast<int>(*threads);
  }
  try {
    options.blobs.Check();
  } catch (const core::Error& error) {
    throw UsageError(std::string("detect: ") + error.what());
  }
  // Progress on a terminal only.
  if (::isatty(STDERR_FILENO)) {
    options.progress = [last = -1](double fraction) mutable {
      const int percent = static_cast<int>(fraction * 100.0);
      if (percent == last) return;
      last = percent;
      std::fprintf(stderr, "\rdetect: %3d %%", percent);
      if (percent >= 100) std::fprintf(stderr, "\n");
    };
  }

  const auto start = std::chrono::steady_clock::now();
  const detect::DetectCaptureReport report = detect::DetectCapture(options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("input:          %s (%s)\n", options.input.string().c_str(),
              report.input_kind == detect::CaptureInputKind::kFrameRecording ? "frame recording" : "image folder");
  std::printf("cameras:        %d\n", report.camera_count);
  std::printf("frames:         %lld\n", static_cast<long long>(report.frame_count));
  std::printf("camera frames:  %lld (%lld dropped)\n", static_cast<long long>(report.camera_frames),
              static_cast<long long>(report.dropped_frames));
  std::printf("blobs:          %lld (%.2f per camera frame, %lld merged)\n", static_cast<long long>(report.centroids),
              report.MeanCentroidsPerFrame(), static_cast<long long>(report.merged));
  std::printf("time:           %.2f s (%.1f camera frames/s)\n", seconds,
              seconds > 0.0 ? static_cast<double>(report.camera_frames) / seconds : 0.0);
  std::printf("written to:     %s\n", options.output.string().c_str());
  if (!options.csv_path.empty()) std::printf("csv:            %s\n", options.csv_path.string().c_str());
  return 0;
}

}  // namespace opticap::cli
