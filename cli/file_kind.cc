#include "file_kind.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <fstream>
#include <sstream>
#include <string>

#include <toml++/toml.h>

namespace opticap::cli {
namespace {

// A scene file's tables (docs/synthetic.md, "Scene files").
constexpr std::array<std::string_view, 8> kSceneTables = {"scene",   "subject",    "motion", "rig",
                                                          "imaging", "visibility", "ghosts", "calibration"};

// Files larger than this are not looked into: they are not small TOML
// configuration files.
constexpr std::uintmax_t kMaxTomlBytes = 16u << 20;

FileKind TomlFileKind(const std::filesystem::path& path) {
  std::error_code status;
  const std::uintmax_t size = std::filesystem::file_size(path, status);
  if (status || size > kMaxTomlBytes) return FileKind::kRig;
  std::ifstream stream(path, std::ios::binary);
  std::ostringstream text;
  text << stream.rdbuf();
  toml::table root;
#if TOML_EXCEPTIONS
  try {
    root = toml::parse(text.str());
  } catch (const toml::parse_error&) {
    return FileKind::kRig;
  }
#else
  toml::parse_result result = toml::parse(text.str());
  if (!result) return FileKind::kRig;
  root = std::move(result).table();
#endif
  bool scene = false;
  for (const auto& [key, node] : root) {
    if (node.is_table() && node.as_table()->contains("matrix")) return FileKind::kRig;
    if (node.is_table() && std::find(kSceneTables.begin(), kSceneTables.end(), key.str()) != kSceneTables.end()) {
      scene = true;
    }
  }
  if (root.get("template") != nullptr && root.get("template")->is_table()) return FileKind::kBodyTemplate;
  if (root.contains("kind")) return FileKind::kBoard;
  return scene ? FileKind::kScene : FileKind::kRig;
}

}  // namespace

FileKind FileKindOf(const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension == ".c3d") return FileKind::kC3d;
  if (extension == ".bvh") return FileKind::kBvh;
  if (extension == ".csv") return FileKind::kCsv;
  if (extension == ".trc") return FileKind::kTrc;
  if (extension == ".toml") return std::filesystem::is_regular_file(path) ? TomlFileKind(path) : FileKind::kRig;
  if (extension == ".ocfr") return FileKind::kFrameRecording;
  if (extension == ".ocob") return FileKind::kObservationRecording;
  return FileKind::kUnknown;
}

std::string_view ToString(FileKind kind) {
  switch (kind) {
    case FileKind::kC3d: return "c3d";
    case FileKind::kBvh: return "bvh";
    case FileKind::kCsv: return "csv";
    case FileKind::kTrc: return "trc";
    case FileKind::kRig: return "rig";
    case FileKind::kBodyTemplate: return "body template";
    case FileKind::kBoard: return "calibration board";
    case FileKind::kScene: return "scene";
    case FileKind::kFrameRecording: return "frame recording";
    case FileKind::kObservationRecording: return "observation recording";
    case FileKind::kUnknown: return "unknown";
  }
  return "unknown";
}

}  // namespace opticap::cli
