#pragma once
// Which kind of file a path names: from its extension (case-insensitive),
// and for .toml from the tables the file holds.

#include <filesystem>
#include <string_view>

namespace opticap::cli {

// .ocfr is a frame recording; .ocob an observation recording. A .toml file
// is a body template when it has a [template] table, a calibration board
// when it has a top-level `kind`, a scene when it has one of the scene
// tables ([scene], [subject], [motion], [rig], [imaging], ...) and no camera
// table (one holding `matrix`); any other .toml, and one that does not read
// as TOML, is a rig file (whose reader then says what is wrong).
enum class FileKind {
  kC3d,
  kBvh,
  kCsv,
  kTrc,
  kRig,
  kBodyTemplate,
  kBoard,
  kScene,
  kFrameRecording,
  kObservationRecording,
  kUnknown
};

FileKind FileKindOf(const std::filesystem::path& path);
std::string_view ToString(FileKind kind);

}  // namespace opticap::cli
