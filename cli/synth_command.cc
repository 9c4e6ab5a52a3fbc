// `opticap synth [--scene NAME|FILE | --replay FILE.c3d] --out DIR [--seed N]
// [--frames N] [--recording | --no-images] [--threads N]`: renders a
// synthetic capture with its exact ground truth (synthetic/capture.h).

#include <unistd.h>

#include <cstdio>
#include <iostream>

#include "command_line.h"
#include "commands.h"
#include "opticap/core/error.h"
#include "opticap/synthetic/capture.h"
#include "opticap/synthetic/scene.h"
#include "opticap/synthetic/scene_file.h"

namespace opticap::cli {
namespace {

constexpr const char* kSynthHelp =
    "usage: opticap synth [--scene NAME|FILE.toml | --replay FILE.c3d] --out DIR\n"
    "                     [--seed N] [--frames N] [--recording | --no-images] [--threads N]\n"
    "\n"
    "Renders a synthetic capture through a virtual camera rig, with its exact ground\n"
    "truth: rig.toml, truth.c3d, truth.bvh, truth_joints.csv, truth_2d.csv and\n"
    "images/camNN/FFFFFF.png (docs/synthetic.md).\n"
    "\n"
    "  --scene NAME|FILE  built-in scene (walk, rom, jog, jump, tpose, calibration;\n"
    "                     default walk) or a scene file (.toml)\n"
    "  --replay FILE.c3d  replay the labelled markers of a C3D take through the\n"
    "                     default rig and imaging\n"
    "  --seed N           seed of the rig, noise, ghosts and drops (default: the scene's)\n"
    "  --frames N         render only N frames (the wand wave's, for calibration)\n"
    "  --recording        write the frames as one frame recording (frames.ocfr)\n"
    "  --no-images        write the truth only\n"
    "  --threads N        rendering threads (default: all cores)\n";

synthetic::Scene SceneFromCommandLine(const CommandLine& command_line) {
  const auto scene_name = command_line.Value("--scene");
  const auto replay = command_line.Value("--replay");
  if (scene_name && replay) throw UsageError("synth: give --scene or --replay, not both");
  if (replay) return synthetic::ReplayScene(*replay);
  if (!scene_name) return synthetic::BuiltInScene("walk");
  const std::filesystem::path as_path(*scene_name);
  if (as_path.extension() == ".toml" || as_path.has_parent_path()) return synthetic::ReadSceneFile(as_path);
  return synthetic::BuiltInScene(*scene_name);
}

}  // namespace

int RunSynth(const std::vector<std::string>& args) {
  const CommandLine command_line("synth", args, {"--scene", "--replay", "--out", "--seed", "--frames", "--threads"},
                                 {"--recording", "--no-images", "--help"});
  if (command_line.Has("--help")) {
    std::cout << kSynthHelp;
    return 0;
  }
  command_line.ExpectPositional(0, "no positional arguments (use --out DIR)");
  const auto out = command_line.Value("--out");
  if (!out) throw UsageError("synth: --out DIR is required");
  if (command_line.Has("--recording") && command_line.Has("--no-images")) {
    throw UsageError("synth: give --recording or --no-images, not both");
  }

  synthetic::Scene scene = SceneFromCommandLine(command_line);
  if (const auto seed = command_line.Integer("--seed")) {
    if (*seed < 0) throw UsageError("synth: --seed must be >= 0");
    scene.seed = static_cast<std::uint64_t>(*seed);
  }
  synthetic::CaptureOptions options;
  options.out_dir = *out;
  if (const auto frames = command_line.Integer("--frames")) {
    if (*frames <= 0 || *frames > 10'000'000) throw UsageError("synth: --frames must be in 1..10000000");
    options.frame_count = static_cast<int>(*frames);
  }
  if (const auto threads = command_line.Integer("--threads")) {
    if (*threads < 1 || *threads > 1024) throw UsageError("synth: --threads must be in 1..1024");
    options.threads = static_cast<int>(*threads);
  }
  if (command_line.Has("--recording")) options.frames = synthetic::FrameOutput::kRecording;
  if (command_line.Has("--no-images")) options.frames = synthetic::FrameOutput::kNone;
  // Progress on a terminal only.
  if (::isatty(STDERR_FILENO)) {
    options.progress = [last = -1](double fraction) mutable {
      const int percent = static_cast<int>(fraction * 100.0);
      if (percent == last) return;
      last = percent;
      std::fprintf(stderr, "\rsynth: %3d %%", percent);
      if (percent >= 100) std::fprintf(stderr, "\n");
    };
  }

  const synthetic::CaptureReport report = synthetic::SynthesizeCapture(scene, options);
  const std::int64_t samples = report.visible_samples + report.hidden_samples;
  std::printf("scene:          %s (seed %llu)\n", scene.name.c_str(), static_cast<unsigned long long>(scene.seed));
  std::printf("cameras:        %d\n", report.camera_count);
  std::printf("frames:         %d\n", report.frame_count);
  std::printf("markers:        %d\n", report.marker_count);
  std::printf("frames written: %lld (%lld dropped)\n", static_cast<long long>(report.frames_written),
              static_cast<long long>(report.dropped_frames));
  if (samples > 0) {
    std::printf("marker views:   %.2f %% visible (%lld of %lld)\n", 100.0 * report.visible_samples / samples,
                static_cast<long long>(report.visible_samples), static_cast<long long>(samples));
  }
  std::printf("written to:     %s\n", options.out_dir.string().c_str());
  for (const std::string& warning : report.warnings) std::fprintf(stderr, "warning: %s\n", warning.c_str());
  return 0;
}

}  // namespace opticap::cli
