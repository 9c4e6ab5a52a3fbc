#include "file_kind.h"

#include <algorithm>
#include <cctype>
#include <string>

namespace opticap::cli {

FileKind FileKindOf(const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension == ".c3d") return FileKind::kC3d;
  if (extension == ".bvh") return FileKind::kBvh;
  if (extension == ".csv") return FileKind::kCsv;
  if (extension == ".trc") return FileKind::kTrc;
  if (extension == ".toml") return FileKind::kRig;
  if (extension == ".ocfr") return FileKind::kFrameRecording;
  return FileKind::kUnknown;
}

std::string_view ToString(FileKind kind) {
  switch (kind) {
    case FileKind::kC3d: return "c3d";
    case FileKind::kBvh: return "bvh";
    case FileKind::kCsv: return "csv";
    case FileKind::kTrc: return "trc";
    case FileKind::kRig: return "rig";
    case FileKind::kFrameRecording: return "frame recording";
    case FileKind::kUnknown: return "unknown";
  }
  return "unknown";
}

}  // namespace opticap::cli
