#pragma once
// Scene files: a TOML file that starts from a built-in scene and changes
// what it names, e.g.
//
//   [scene]
//   base = "walk"          # built-in scene to start from (default "walk")
//   name = "walk-16cams"
//   seed = 7
//   [rig]
//   camera_count = 16
//   [imaging]
//   noise = false
//
// Every table and key is listed in docs/synthetic.md; an unknown table or
// key, a value of the wrong type or out of range is an error naming the file,
// table and key. WriteSceneFile writes every parameter of a scene, so the
// file a capture leaves (scene.toml) reproduces it exactly.

#include <filesystem>
#include <string>

#include "opticap/synthetic/scene.h"

namespace opticap::synthetic {

// Throws core::FileError naming the file and what is wrong. Relative motion
// file paths are taken relative to the scene file's folder.
Scene ReadSceneFile(const std::filesystem::path& path);
Scene ParseSceneToml(std::string_view text, const std::filesystem::path& display_path);

std::string FormatSceneToml(const Scene& scene);
void WriteSceneFile(const Scene& scene, const std::filesystem::path& path);  // atomically

}  // namespace opticap::synthetic
