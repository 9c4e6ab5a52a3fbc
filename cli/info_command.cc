#include "info_command.h"

#include "command_line.h"
#include "commands.h"
#include "file_kind.h"
#include "opticap/core/error.h"

namespace opticap::cli {

int RunInfo(const std::vector<std::string>& args) {
  const CommandLine command_line("info", args, {}, {"--json"});
  command_line.ExpectPositional(1, "one FILE");
  const std::filesystem::path path = command_line.Positional()[0];
  const bool json = command_line.Has("--json");
  switch (FileKindOf(path)) {
    case FileKind::kC3d: PrintC3dInfo(path, json); return 0;
    case FileKind::kBvh: PrintBvhInfo(path, json); return 0;
    case FileKind::kRig: PrintRigInfo(path, json); return 0;
    case FileKind::kBodyTemplate: PrintBodyTemplateInfo(path, json); return 0;
    case FileKind::kBoard: PrintBoardInfo(path, json); return 0;
    case FileKind::kScene: PrintSceneInfo(path, json); return 0;
    case FileKind::kFrameRecording: PrintFrameRecordingInfo(path, json); return 0;
    case FileKind::kObservationRecording: PrintObservationRecordingInfo(path, json); return 0;
    default: break;
  }
  throw core::FileError(path, "unknown file type (expected .c3d, .bvh, .toml, .ocfr or .ocob)");
}

}  // namespace opticap::cli
