#pragma once
// Which kind of file a path names, from its extension (case-insensitive).

#include <filesystem>
#include <string_view>

namespace opticap::cli {

// .toml is a rig file; .ocfr a frame recording.
enum class FileKind { kC3d, kBvh, kCsv, kTrc, kRig, kFrameRecording, kUnknown };

FileKind FileKindOf(const std::filesystem::path& path);
std::string_view ToString(FileKind kind);

}  // namespace opticap::cli
