#pragma once
// `opticap info FILE [--json]`: the printers behind it, one per file kind.

#include <filesystem>

namespace opticap::cli {

void PrintC3dInfo(const std::filesystem::path& path, bool json);
void PrintBvhInfo(const std::filesystem::path& path, bool json);
void PrintRigInfo(const std::filesystem::path& path, bool json);             // rig file (.toml)
void PrintBodyTemplateInfo(const std::filesystem::path& path, bool json);    // body template (.toml)
void PrintBoardInfo(const std::filesystem::path& path, bool json);           // calibration board (.toml)
void PrintSceneInfo(const std::filesystem::path& path, bool json);           // synthetic scene (.toml)
void PrintFrameRecordingInfo(const std::filesystem::path& path, bool json);  // .ocfr
void PrintObservationRecordingInfo(const std::filesystem::path& path, bool json);  // .ocob

}  // namespace opticap::cli
