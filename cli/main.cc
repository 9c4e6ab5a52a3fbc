// opticap: one name → handler table; each handler parses its arguments into
// typed options and calls a library function.

#include <cstdio>
#include <exception>
#include <iostream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "command_line.h"
#include "commands.h"
#include "opticap/core/error.h"

namespace {

using opticap::cli::CommandHandler;

struct Command {
  std::string_view name;
  CommandHandler handler;
  std::string_view usage;
};

constexpr Command kCommands[] = {
    {"info", opticap::cli::RunInfo, "info FILE [--json]           summary of a .c3d, .bvh, rig (.toml) or recording (.ocfr, .ocob)"},
    {"convert", opticap::cli::RunConvert,
     "convert IN OUT [options]     c3d→csv|trc|c3d, bvh→csv|bvh (see --help)"},
    {"synth", opticap::cli::RunSynth,
     "synth [--scene NAME|FILE] --out DIR [--seed N] [--frames N]\n"
     "                               rendered capture with exact ground truth (see --help)"},
    {"detect", opticap::cli::RunDetect,
     "detect INPUT --out OBS.ocob  2D marker centroids of a capture folder or .ocfr (see --help)"},
    {"calibrate", opticap::cli::RunCalibrate,
     "calibrate --from DIR --out RIG.toml [--report FILE.json] [--intrinsics-only] [--intrinsics RIG]\n"
     "                               a camera rig from a calibration session folder (see --help)"},
    {"reconstruct", opticap::cli::RunReconstruct,
     "reconstruct --rig RIG --obs OBS --out TAKE.c3d [--markerset NAME|FILE] [--fill-gaps N]\n"
     "                               labelled 3D trajectories from 2D observations (see --help)"},
    {"solve", opticap::cli::RunSolve,
     "solve TAKE.c3d --skeleton NAME|FILE --out TAKE.bvh [--report FILE.json] [--smooth W]\n"
     "                               joint rotations of a skeleton from a labelled take, as BVH (see --help)"},
};

void PrintUsage(std::FILE* stream) {
  std::fprintf(stream, "usage: opticap COMMAND [ARGS]\n\ncommands:\n");
  for (const Command& command : kCommands) {
    std::fprintf(stream, "  %.*s\n", static_cast<int>(command.usage.size()), command.usage.data());
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    PrintUsage(stderr);
    return 2;
  }
  const std::string_view name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    PrintUsage(stdout);
    return 0;
  }
  for (const Command& command : kCommands) {
    if (command.name != name) continue;
    std::vector<std::string> args(argv + 2, argv + argc);
    try {
      return command.handler(args);
    } catch (const opticap::cli::UsageError& error) {
      std::cerr << "opticap " << error.what() << "\n";
      return 2;
    } catch (const opticap::core::Error& error) {
      std::cerr << "opticap " << name << ": " << error.what() << "\n";
      return 1;
    } catch (const std::exception& error) {
      std::cerr << "opticap " << name << ": " << error.what() << "\n";
      return 1;
    }
  }
  std::cerr << "opticap: unknown command '" << name << "' (try 'opticap --help')\n";
  return 2;
}
